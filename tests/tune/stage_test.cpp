// The stage table: what Stage::parse reads from a stage name (back-end, algorithm, the kind of
// search) against NLopt's own description of each algorithm, the stages it refuses with their
// message, and the rules that go by the parsed stage.
#include "sltune/tune/stage.hpp"

#include <gtest/gtest.h>
#include <nlopt.h>

#include <string>
#include <vector>

#include "../test_util.hpp"
#include "tune/backend.hpp"  // nlopt_known, nlopt_supported: internal to the back-ends
#include "sltune/error.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/tune/tuner.hpp"

namespace {

using sltune::tune::Stage;

Stage Parse(const std::string& text) {
  std::string why;
  const auto stage = Stage::parse(text, &why);
  EXPECT_TRUE(stage.has_value()) << why;
  return stage.value_or(Stage{});
}

TEST(Stage, NamesItsBackEndAndAlgorithm) {
  const Stage cobyla = Parse("nlopt:LN_COBYLA");
  EXPECT_EQ(cobyla.text, "nlopt:LN_COBYLA");
  EXPECT_EQ(cobyla.backend, "nlopt");
  EXPECT_EQ(cobyla.algorithm, "LN_COBYLA");
  const Stage ceres = Parse("ceres");
  EXPECT_EQ(ceres.backend, "ceres");
  EXPECT_EQ(ceres.algorithm, "");
}

TEST(Stage, KindOfSearch) {
  const Stage cobyla = Parse("nlopt:LN_COBYLA");
  EXPECT_TRUE(cobyla.local());
  EXPECT_FALSE(cobyla.uses_gradient);
  const Stage slsqp = Parse("nlopt:LD_SLSQP");
  EXPECT_TRUE(slsqp.local());
  EXPECT_TRUE(slsqp.uses_gradient);
  EXPECT_FALSE(slsqp.smooth_constraint_models);
  const Stage isres = Parse("nlopt:GN_ISRES");
  EXPECT_TRUE(isres.global);
  EXPECT_FALSE(isres.local());
  EXPECT_FALSE(isres.uses_gradient);
  const Stage ceres = Parse("ceres");  // a trust region on exact Jacobians
  EXPECT_TRUE(ceres.local());
  EXPECT_TRUE(ceres.uses_gradient);
  EXPECT_TRUE(Parse("nlopt:LD_MMA").smooth_constraint_models);
  EXPECT_TRUE(Parse("nlopt:LD_CCSAQ").smooth_constraint_models);
}

// NLopt describes each algorithm as "(local, ...)" or "(global, ...)" and "no-derivative" or
// "derivative": the parsed kind agrees with that for every algorithm the back-end runs.
TEST(Stage, AgreesWithNloptsDescriptionOfEveryAlgorithm) {
  for (const std::string& name : sltune::tune::detail::nlopt_supported()) {
    SCOPED_TRACE(name);
    const Stage s = Parse("nlopt:" + name);
    EXPECT_EQ(s.backend + ":" + s.algorithm, s.text);
    const std::string about = nlopt_algorithm_name(nlopt_algorithm_from_string(name.c_str()));
    const bool global = about.find("(global") != std::string::npos;
    const bool local = about.find("(local") != std::string::npos;
    const bool no_derivative = about.find("no-derivative") != std::string::npos;
    const bool derivative = !no_derivative && about.find("derivative") != std::string::npos;
    EXPECT_TRUE(!global || s.global) << about;
    EXPECT_TRUE(!local || s.local()) << about;
    EXPECT_TRUE(!no_derivative || !s.uses_gradient) << about;
    EXPECT_TRUE(!derivative || s.uses_gradient) << about;
  }
}

TEST(Stage, UnknownStagesAreRefusedWithWhatIsExpected) {
  for (const char* text :
       {"LN_COBYLA", "nlopt:LN_NOPE", "nlopt:", "nlopt", "ceres:LM", "Ceres", "", "pagmo:cmaes"}) {
    SCOPED_TRACE(text);
    std::string why;
    EXPECT_FALSE(Stage::parse(text, &why).has_value());
    const std::string expected = "unknown optimiser '" + std::string(text) +
                                 "'; expected ceres or nlopt:NAME with NAME one of ";
    EXPECT_EQ(why.rfind(expected, 0), 0u) << why;
    for (const std::string& supported : sltune::tune::detail::nlopt_supported())
      EXPECT_NE(why.find(supported, expected.size()), std::string::npos) << supported;
    EXPECT_EQ(why.find('\n'), std::string::npos);
    EXPECT_EQ(why, sltune::tune::stage_error(text));
  }
  EXPECT_FALSE(Stage::parse("nlopt:LN_NOPE").has_value());  // without a reason asked for
}

TEST(Stage, KnownAlgorithmsTheBackEndCannotRunAreRefusedAsSuch) {
  for (const char* name : {"LN_NEWUOA", "G_MLSL", "LD_AUGLAG", "GD_STOGO"}) {
    SCOPED_TRACE(name);
    std::string why;
    EXPECT_FALSE(Stage::parse(std::string("nlopt:") + name, &why).has_value());
    EXPECT_EQ(why.rfind("NLopt algorithm 'nlopt:" + std::string(name) + "' is not supported", 0),
              0u)
        << why;
    for (const std::string& supported : sltune::tune::detail::nlopt_supported())
      EXPECT_NE(why.find(supported), std::string::npos) << supported;
  }
}

// The rule tune() checks at the start's evaluation: a first stage that follows the gradient
// cannot leave a start that diverges when no rollout may diverge.
TEST(Stage, GradientFirstStageFromADivergingStartIsRefused) {
  sltune::eval::EvalSpec spec;
  spec.constraints.no_divergence = true;
  using sltune::tune::diverging_start_error;
  for (const char* first : {"nlopt:LD_SLSQP", "ceres"}) {
    SCOPED_TRACE(first);
    const std::string why = diverging_start_error({first, "nlopt:LN_COBYLA"}, spec, 3);
    EXPECT_EQ(why.rfind(std::string(first) + " follows the gradient", 0), 0u) << why;
    EXPECT_NE(why.find("diverges on 3 training rollout(s)"), std::string::npos) << why;
    EXPECT_NE(why.find(std::string("stages: [nlopt:LN_SBPLX, ") + first + "]"), std::string::npos)
        << why;
    EXPECT_EQ(diverging_start_error({first}, spec, 0), "");
  }
  EXPECT_EQ(diverging_start_error({"nlopt:LN_SBPLX", "nlopt:LD_SLSQP"}, spec, 3), "");
  spec.constraints.no_divergence = false;
  EXPECT_EQ(diverging_start_error({"nlopt:LD_SLSQP"}, spec, 3), "");
}

// ... and tune() applies it at the start's evaluation: fast gain learning (alpha_d at its bound)
// diverges in the sampled reading.
TEST(Stage, TuneRefusesAGradientStageFromADivergingStart) {
  sltune::tune::TuneProblem p =
      sltune::io::load_tune_problem(sltune::test::source_path("tests/data/tiny_tune.yaml"));
  p.eval.constraints.no_divergence = true;
  p.space.start.alpha_d = p.space.start.alpha1 = 20;
  sltune::tune::TuneOptions o = p.options;
  o.stages = {"nlopt:LD_SLSQP"};
  try {
    sltune::tune::tune(p, o);
    ADD_FAILURE() << "tune() accepted the start";
  } catch (const sltune::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(": optimizer: nlopt:LD_SLSQP follows the gradient"),
              std::string::npos)
        << e.what();
  }
  o.stages = {"nlopt:LN_SBPLX", "nlopt:LD_SLSQP"};
  o.max_evals = 2;
  EXPECT_NO_THROW(sltune::tune::tune(p, o));
}

}  // namespace

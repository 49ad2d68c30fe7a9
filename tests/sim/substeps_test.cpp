// The plant on its own step: `substeps: auto` keeps RK4 stable on a stiff wrist at 100 Hz where
// one step per sample diverges, a fixed count that is too small warns, the substepped run
// converges to a fine-step run at fourth order, the armature read from a Drake-style
// transmission makes the wrist slow again, and the shipped problems need one step.
#include "sltune/sim/substeps.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "sltune/eval/evaluator.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/sim/problem.hpp"
#include "wrist.hpp"

namespace {

using namespace sltune;

class Substeps : public test::TempDirTest {
 protected:
  Substeps() : TempDirTest("sltune_substeps_") {}

  sim::Problem Load(const std::string& substeps, double armature = 0,
                    const std::string& mode = "sampled") {
    const std::string urdf = Write("wrist.urdf", test::WristUrdf(armature));
    return io::load_problem(Write("wrist.yaml", test::WristProblem(urdf, substeps, mode)));
  }
};

sim::RolloutResult<double> RunCase(const sim::Problem& p, sim::Trace* trace = nullptr) {
  return sim::simulate(p, p.cases[0], p.cases[0].design, p.settings.mode, trace);
}

TEST_F(Substeps, StiffWristAt100HzDivergesOnOneStepAndHoldsWithAuto) {
  const sim::Problem one = Load("1");
  EXPECT_TRUE(RunCase(one).diverged) << "RK4 at h lambda = 5 should blow up";
  const sim::Problem autos = Load("auto");
  EXPECT_TRUE(autos.warnings.empty());
  const sim::Stiffness s =
      sim::stiffness(autos.truth, autos.cases[0], autos.settings, sim::Mode::kSampled);
  EXPECT_NEAR(s.rate, test::WristRate(0), 1e-6 * test::WristRate(0));
  EXPECT_EQ(s.coord, 1) << "the fast mode is the wrist's";
  // ceil(0.01 x 503.5 / 2) = 3 steps of 3.3 ms: h lambda = 1.68.
  EXPECT_EQ(sim::substeps(autos.truth, autos.cases[0], autos.settings, sim::Mode::kSampled), 3);
  const auto r = RunCase(autos);
  EXPECT_FALSE(r.diverged);
  EXPECT_LT(r.whole.max_abs.maxCoeff(), 0.5) << "tracks";
}

TEST_F(Substeps, AFixedCountThatIsTooSmallWarnsOnce) {
  const sim::Problem p = Load("2");
  ASSERT_EQ(p.warnings.size(), 1u);
  const std::string& w = p.warnings[0];
  for (const std::string& phrase :
       {std::string("wrist.yaml:3:"), std::string("warning"), std::string("'wrist'"),
        std::string("503.5 /s"), std::string("substeps: 3"), std::string("sampled")})
    EXPECT_NE(w.find(phrase), std::string::npos) << w << " lacks " << phrase;
  EXPECT_EQ(w.find('\n'), std::string::npos);
  EXPECT_TRUE(Load("3").warnings.empty());
}

// A problem file's substeps: auto or a whole number in [1, 1000].
TEST_F(Substeps, RefusesWhatIsNotACount) {
  const std::string urdf = Write("wrist.urdf", test::WristUrdf());
  for (const char* bad : {"0", "2.5", "autos", "1001"}) {
    const std::string path = Write("bad.yaml", test::WristProblem(urdf, bad));
    EXPECT_TRUE(test::ThrowsConfigErrorAt(
        [&] { io::load_problem(path); }, path,
        test::PositionOf(test::ReadFile(path), std::string("substeps: ") + bad, 10),
        {"expected auto or a whole number"}))
        << bad;
  }
}

// Both readings converge at fourth order in the substep: the final state's distance to a run of
// 32 times the substeps falls 16-fold per halving. (Smooth runs: the wrist tracks sinusoids, no
// pulse. The sampled reading integrates the stiff wrist under the held u; the continuous one
// integrates the closed loop, whose nominal model cancels the damping: fewer steps suffice.)
TEST_F(Substeps, ConvergeToAFineStepRunAtFourthOrder) {
  for (const auto& run : {std::pair<std::string, int>{"sampled", 16}, {"continuous", 1}}) {
    const std::string mode = run.first;  // (no structured binding: lambdas capture it below)
    const int first = run.second;
    SCOPED_TRACE(mode);
    auto final_state = [&](int n) {
      const sim::Problem p = Load(std::to_string(n), 0, mode);
      sim::Trace trace(p.dof(), 0);
      EXPECT_FALSE(RunCase(p, &trace).diverged);
      return Eigen::VectorXd(trace.rows.row(trace.used - 1).segment(1, 2 * p.dof()).transpose());
    };
    const Eigen::VectorXd fine = final_state(32 * first);
    double previous = 0;
    for (int n : {first, 2 * first, 4 * first}) {
      const double err = (final_state(n) - fine).norm();
      EXPECT_GT(err, 1e-13) << "above rounding";
      if (previous > 0) {
        EXPECT_GT(previous / err, 12.0) << n << " substeps";
        EXPECT_LT(previous / err, 20.0) << n << " substeps";
      }
      previous = err;
    }
  }
}

// The motor's inertia, read from drake:rotor_inertia x drake:gear_ratio^2, is on M's diagonal:
// a realistic 0.1 kg m^2 makes the wrist's mode 5 /s, one step is stable again.
TEST_F(Substeps, ArmatureFromATransmissionMakesTheWristSlow) {
  const sim::Problem p = Load("auto", 0.1);
  const auto& truth = std::get<model::UrdfRobot2>(p.truth);
  EXPECT_NEAR(truth.p[truth.model->armature_index() + 1], 0.1, 1e-15);
  EXPECT_EQ(truth.p[truth.model->armature_index()], 0.0);
  const sim::Stiffness s = sim::stiffness(p.truth, p.cases[0], p.settings, sim::Mode::kSampled);
  EXPECT_NEAR(s.rate, test::WristRate(0.1), 1e-6 * test::WristRate(0.1));
  EXPECT_EQ(sim::substeps(p.truth, p.cases[0], p.settings, sim::Mode::kSampled), 1);
  EXPECT_FALSE(RunCase(Load("1", 0.1)).diverged);
}

// Every shipped problem's sets take one step per sample in both readings, so their results
// (and golden files) are those of the single-step rollout.
TEST(SubstepsShipped, EveryShippedProblemNeedsOneStep) {
  for (const char* name : {"ppr_paper", "ppr_paper_urdf", "ppr_robust", "arm2_demo", "arm2_urdf",
                           "ur5e_robust", "ur5e_task", "panda_robust"}) {
    SCOPED_TRACE(name);
    tune::TuneProblem tp =
        io::load_tune_problem(test::source_path(std::string("problems/") + name + ".yaml"));
    // The Panda's elastic joints are modes of their own (SubstepsShipped.PandasSprings...).
    tp.sim.settings.loop.elastic = false;
    EXPECT_EQ(tp.sim.settings.substeps, 0) << "auto";
    EXPECT_TRUE(tp.sim.warnings.empty());
    for (const auto& c : tp.sim.cases)
      for (const sim::Mode m : {sim::Mode::kContinuous, sim::Mode::kSampled})
        EXPECT_EQ(sim::substeps(tp.sim.truth, c, tp.sim.settings, m), 1) << c.name;
    for (const auto& plants : {eval::training_plants(tp.sim, tp.eval.uncertainty),
                               eval::validation_plants(tp.sim, tp.eval.uncertainty)}) {
      if (plants.empty()) continue;  // a problem without uncertainty: its true plant only
      const eval::Evaluator ev(tp.sim, tp.eval, plants, {}, 1);
      for (size_t c = 0; c < tp.sim.cases.size(); ++c)
        for (const sim::Mode m : {sim::Mode::kContinuous, sim::Mode::kSampled})
          EXPECT_EQ(ev.substeps(static_cast<int>(c), m), 1) << tp.sim.cases[c].name;
    }
  }
}

// The Panda's springs are faster than anything its rigid arm has: `auto` takes as many steps as
// the linearised link-and-motor system's fastest mode needs at the sample rate (the true arm's
// one, its stiffest training arms' more); the motors' inertia behind a spring of K has a mode
// of at least sqrt(K / B).
TEST(SubstepsShipped, PandasSpringsSetItsSteps) {
  const tune::TuneProblem tp =
      io::load_tune_problem(test::source_path("problems/panda_robust.yaml"));
  ASSERT_TRUE(tp.sim.settings.loop.elastic);
  const auto& truth = std::get<model::UrdfRobotT<7>>(tp.sim.truth);
  for (const auto& c : tp.sim.cases) {
    const sim::Stiffness s = sim::elastic_stiffness(truth, c, tp.sim.settings);
    for (int i = 0; i < 7; ++i)
      EXPECT_GE(s.rate, std::sqrt(truth.stiffness(i) / truth.armature(i)));
    EXPECT_EQ(sim::substeps(tp.sim.truth, c, tp.sim.settings, sim::Mode::kSampled),
              sim::substeps_for(s.rate, tp.sim.settings.step));
    // The continuous reading has no loop: the rigid arm's one step.
    EXPECT_EQ(sim::substeps(tp.sim.truth, c, tp.sim.settings, sim::Mode::kContinuous), 1);
  }
}

}  // namespace

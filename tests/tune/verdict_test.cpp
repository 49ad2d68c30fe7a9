// The verdict runs the box: gains that hold on every validation plant but diverge on a light
// corner of the uncertainty box are not adopted, and the reason names the box; without the box
// run (a quick look) the same gains pass that check. The neighbourhood names the rounded and
// +-1 % designs. The box run's size follows the tune's.
#include "sltune/app/verdict.hpp"

#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <vector>

#include "../test_util.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/tune_report.hpp"

namespace sltune::test {
namespace {

bool Diverges(const std::vector<eval::Comparison>& cmps) {
  for (const auto& c : cmps)
    for (const auto& cell : c.cells[0])
      if (cell.diverged > 0) return true;
  return false;
}

bool HasReason(const eval::Verdict& v, const std::string& phrase) {
  for (const auto& r : v.adoption.reasons)
    if (r.find(phrase) != std::string::npos) return true;
  return false;
}

TEST(Verdict, RefusesGainsThatDivergeOnTheBoxThoughNotOnTheValidationPlants) {
  tune::TuneProblem tp = io::load_tune_problem(source_path("tests/data/ppr_small.yaml"));
  tp.eval.objective.modes = {sim::Mode::kSampled};
  tp.eval.uncertainty.validation = {{eval::Sampling::kUniform, 4, 2}};
  // Gains held (no learning) and a velocity gain raised until, in the sampled reading at
  // h = 0.05 s, the box's corners hold a diverging plant (the lighter plants see a larger loop
  // gain M^-1 M^) while the validation plants and the true plant do not.
  tune::TuneResult r;
  r.case_names = {""};
  r.rollouts = 40000;
  control::Design<double> d{};
  d.k1d = 1, d.k2d = 2, d.alpha1 = d.alpha2 = 0, d.alpha_d = 0.5, d.k1_0 = 4;
  const std::vector<double> corners =
      eval::unit_points(eval::Sampling::kCorners, 0, tp.eval.uncertainty.dims(), 0);
  std::vector<eval::PlantSample> box;
  for (size_t i = 0; i < corners.size(); i += tp.eval.uncertainty.dims())
    box.push_back(eval::box_plant(
        tp.sim, tp.eval.uncertainty,
        {corners.begin() + i, corners.begin() + i + tp.eval.uncertainty.dims()}, "corner"));
  bool found = false;
  for (double k2 = 20; k2 < 60 && !found; k2 *= 1.02) {
    d.k2_0 = k2;
    const eval::LabelledGains set{"d", {d, d}};
    found = !Diverges(eval::compare_standard(tp.sim, tp.eval, {set, set}, 2)) &&
            Diverges({eval::compare(tp.sim, tp.eval, {set, set}, box, "corners", 2)});
  }
  ASSERT_TRUE(found) << "no velocity gain diverges on a corner alone";
  r.designs = {d};

  const eval::Verdict quick = app::verdict(tp, r, 2, false);
  EXPECT_FALSE(Diverges(quick.comparisons));
  EXPECT_FALSE(quick.box.run);
  EXPECT_FALSE(HasReason(quick, "box"));
  EXPECT_NE(io::verdict_line(quick).find("box: not run (--no-box"), std::string::npos);

  std::vector<std::tuple<std::string, int, int>> steps;
  const eval::Verdict full = app::verdict(
      tp, r, 2, true,
      [&](const std::string& what, int done, int total) { steps.emplace_back(what, done, total); });
  // Its steps as they start, numbered 0..N-1 of N: the validation plants, verify's (the search,
  // a compass search per (case, mode), the certificate), the neighbourhood.
  const std::vector<std::string> expected{"the validation plants",
                                          "box search",
                                          "compass search, case_I sampled",
                                          "compass search, case_III sampled",
                                          "certificate",
                                          "neighbourhood"};
  ASSERT_EQ(steps.size(), expected.size());
  for (size_t i = 0; i < steps.size(); ++i) {
    const auto& [what, done, total] = steps[i];
    EXPECT_EQ(what.rfind("verdict: ", 0), 0u) << what;
    EXPECT_NE(what.find(expected[i]), std::string::npos) << what;
    EXPECT_EQ(done, static_cast<int>(i)) << what;
    EXPECT_EQ(total, static_cast<int>(expected.size())) << what;
  }
  ASSERT_TRUE(full.box.run);
  EXPECT_FALSE(full.adoption.adopt);
  ASSERT_FALSE(full.box.diverging.empty());
  EXPECT_TRUE(HasReason(full, "the box search found a plant on which the tuned gains diverge"));
  EXPECT_NE(full.box.diverging[0].find("sampled at m3 = "), std::string::npos)
      << full.box.diverging[0];
  // Rounded, then +-1 % on each of the 7 free parameters.
  EXPECT_TRUE(full.neighbourhood.run);
  EXPECT_EQ(full.neighbourhood.designs, 15);
  EXPECT_NE(io::verdict_line(full).find("neighbours (rounded, +-1 %): 15"), std::string::npos);
  // A stopped tune's best gains are written at once: judged on the validation plants alone.
  r.interrupted = true;
  const eval::Verdict stopped = app::verdict(tp, r, 2, true);
  EXPECT_FALSE(stopped.box.run);
  EXPECT_NE(io::verdict_line(stopped).find("box: not run (interrupted"), std::string::npos);
}

// Half of the box run's plant runs for the certificate (verify's 688 at most), a quarter for the
// global search; more tune, more box.
TEST(Verdict, TheBoxRunGrowsWithTheTuneUpToVerifysOwn) {
  const tune::TuneProblem tp = io::load_tune_problem(source_path("tests/data/ppr_small.yaml"));
  const int cms = 2 * 2;  // cases x modes
  const eval::VerifyOptions small = app::box_options(tp, 400.0 * cms, 1);
  EXPECT_EQ(eval::certificate_size(small.epsilon, small.beta), 200);
  EXPECT_EQ(small.search_points, 100 - 8) << "a quarter, less the box's 8 corners";
  const eval::VerifyOptions big = app::box_options(tp, 1e7, 1);
  EXPECT_EQ(eval::certificate_size(big.epsilon, big.beta), eval::certificate_size(0.01, 1e-3));
  EXPECT_EQ(big.search_points, 1024);
  EXPECT_EQ(big.polish_iterations, 40);
}

}  // namespace
}  // namespace sltune::test

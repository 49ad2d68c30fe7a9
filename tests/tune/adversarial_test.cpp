// Adversarial training (uncertainty.adversarial): the plants the worst-case search adds are worse
// for the design than every training plant, as the reference rollout re-simulates them; the
// tune with rounds records them, repeats bit for bit at 1 and 2 threads, and resumes from a
// journal cut inside a round to the uninterrupted gains; bad settings are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "../cli/cli_util.hpp"
#include "sltune/eval/verify.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::test {
namespace {

namespace fs = std::filesystem;

std::string TinyText() { return ReadFile(source_path("tests/data/tiny_tune.yaml")); }

/// tiny_tune.yaml with `line` added under uncertainty.
std::string WithUncertainty(const std::string& line) {
  std::string t = TinyText();
  const std::string key = "uncertainty:\n";
  t.insert(t.find(key) + key.size(), "  " + line + "\n");
  return t;
}

/// The value of target `name` ("peak_u:<coordinate>", "ise", "divergence") of `d` on `plant`
/// in (case c, mode), by the reference rollout.
double Target(const tune::TuneProblem& tp, const eval::PlantSample& plant, int c, sim::Mode mode,
              const control::Design<double>& d, const std::string& name) {
  sim::Problem p = tp.sim;
  p.truth = plant.plant;
  sim::Scenario sc = p.cases[c];
  sc.disturbance.scale(plant.disturbance_scale);
  const auto r = sim::simulate(p, sc, d, mode);
  if (r.diverged) return name == "divergence" ? INFINITY : -INFINITY;
  const auto coords = p.coordinates();
  for (size_t i = 0; i < coords.size(); ++i)
    if (name == "peak_u:" + coords[i]) return r.peak_u(static_cast<int>(i));
  double ise = 0;
  for (int i = 0; i < p.dof(); ++i) ise += tp.eval.objective.error_weight[i] * r.whole.ise(i);
  return ise;
}

TEST(Adversarial, AddedPlantsAreWorseThanEveryTrainingPlantByTheReferenceRollout) {
  const tune::TuneProblem tp = io::load_tune_problem(source_path("tests/data/tiny_tune.yaml"));
  const std::vector<eval::PlantSample> training =
      eval::training_plants(tp.sim, tp.eval.uncertainty);
  const control::Design<double> d = tp.sim.cases[1].design;
  eval::VerifyOptions o;
  o.search_points = 32;
  o.polish_iterations = 8;
  o.threads = 2;
  const std::vector<eval::WorstPlant> found = eval::worst_plants(
      tp.sim, tp.eval, {"d", std::vector(tp.sim.cases.size(), d)}, training, 4, o);
  ASSERT_FALSE(found.empty());  // 5 training plants cannot hold the worst of a +-20 % box
  EXPECT_LE(found.size(), 4u);
  for (size_t k = 0; k < found.size(); ++k) {
    const eval::WorstPlant& w = found[k];
    SCOPED_TRACE(w.target);
    if (k > 0) {
      EXPECT_LE(w.excess, found[k - 1].excess);  // the largest excess first
    }
    const sim::Mode mode = tp.eval.objective.modes[w.mode_index];
    double best = -INFINITY;
    for (const eval::PlantSample& p : training)
      if (p.limited) best = std::max(best, Target(tp, p, w.case_index, mode, d, w.target));
    const double there = Target(tp, w.plant, w.case_index, mode, d, w.target);
    EXPECT_GT(there, best);
    // Its role: in the cost and the limits, or where the design diverges for stability only.
    EXPECT_EQ(w.plant.scored, std::isfinite(there));
    EXPECT_EQ(w.plant.limited, std::isfinite(there));
    if (std::isfinite(there)) {
      EXPECT_NEAR(w.excess, there / best, 1e-7 * w.excess);
    }
  }
}

TEST(Adversarial, SettingsAreReadAndBadOnesRefused) {
  const tune::TuneProblem tp = io::load_tune_problem_text(
      WithUncertainty("adversarial: {rounds: 2, plants: 3}"), source_path("tests/data/x.yaml"));
  EXPECT_EQ(tp.eval.uncertainty.adversarial_rounds, 2);
  EXPECT_EQ(tp.eval.uncertainty.adversarial_plants, 3);
  EXPECT_EQ(tp.eval.uncertainty.adversarial_points, 1024);  // verify's search by default
  EXPECT_EQ(tp.eval.uncertainty.adversarial_iterations, 40);
  const tune::TuneProblem light = io::load_tune_problem_text(
      WithUncertainty("adversarial: {rounds: 1, plants: 2, points: 64, iterations: 0}"),
      source_path("tests/data/x.yaml"));
  EXPECT_EQ(light.eval.uncertainty.adversarial_points, 64);
  EXPECT_EQ(light.eval.uncertainty.adversarial_iterations, 0);
  for (const char* bad : {"adversarial: {rounds: 0, plants: 3}", "adversarial: {rounds: 2}",
                          "adversarial: {rounds: 2, plants: 3, size: 1}",
                          "adversarial: {rounds: 2, plants: 3, points: 0}",
                          "adversarial: {rounds: 2, plants: 3, iterations: -1}"}) {
    SCOPED_TRACE(bad);
    try {
      io::load_tune_problem_text(WithUncertainty(bad), source_path("tests/data/x.yaml"));
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("x.yaml:"), std::string::npos) << e.what();
    }
  }
  tune::TuneOptions o = tp.options;
  o.per_case = true;
  EXPECT_THROW(o.validate(tp.space, tp.eval, tp.sim.source), ConfigError);
}

class AdversarialCli : public CliTest {
 protected:
  AdversarialCli() : CliTest("sltune_adversarial_test_") {}

  void SetUp() override {
    CliTest::SetUp();
    Write("adv.yaml", WithUncertainty("adversarial: {rounds: 2, plants: 3}"));
  }

  RunResult Tune(const fs::path& out, const std::string& extra = "") const {
    return Run("tune " + Quote((dir_ / "adv.yaml").string()) + " --max-evals 40 --out " +
               Quote(out.string()) + extra);
  }
};

TEST_F(AdversarialCli, RoundsAreRecordedRepeatAtAnyThreadCountAndResume) {
  const fs::path one = dir_ / "one", two = dir_ / "two", cut = dir_ / "cut";
  ASSERT_EQ(Tune(one, " --threads 1").code, 0);
  ASSERT_EQ(Tune(two, " --threads 2").code, 0);
  EXPECT_EQ(ReadFile(one / "gains.yaml"), ReadFile(two / "gains.yaml"));
  const std::string journal = ReadFile(one / "journal.jsonl");
  EXPECT_EQ(journal, ReadFile(two / "journal.jsonl"));
  const auto report = nlohmann::json::parse(ReadFile(one / "report.json"));
  const auto& rounds = report.at("results").at(0).at("adversarial");
  ASSERT_GE(rounds.size(), 1u);
  ASSERT_FALSE(rounds[0].at("added").empty());
  for (const auto& p : rounds[0].at("added")) EXPECT_GT(p.at("excess").get<double>(), 1.0);
  // The journal (a header, then the run's start and 40 evaluations, then each round's) cut in
  // the second round, then resumed: the same gains and the same journal.
  const std::vector<std::string> lines = LinesWithNewline(journal);
  ASSERT_GT(lines.size(), 95u);
  fs::create_directories(cut);
  std::string head;
  for (size_t i = 0; i < 95; ++i) head += lines[i];
  WriteFile(cut / "journal.jsonl", head);
  const RunResult r = Tune(cut, " --threads 2 --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ReadFile(cut / "gains.yaml"), ReadFile(one / "gains.yaml"));
  EXPECT_EQ(ReadFile(cut / "journal.jsonl"), journal);
}

}  // namespace
}  // namespace sltune::test

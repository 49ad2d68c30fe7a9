// The design space (x <-> design, bounds, fixed parameters, the best condition (21) margin of a
// box) and tune() on a small problem: descent from the start, feasibility, bounds,
// reproducibility (seed, threads), every optimiser back-end, interruption and option checks.
#include "sltune/tune/tuner.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cctype>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "tune/backend.hpp"  // nlopt_known, nlopt_supported: internal to the back-ends
#include "sltune/error.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"

namespace {

using Design = sltune::control::Design<double>;
using sltune::tune::DesignSpace;
using sltune::tune::TuneOptions;
using sltune::tune::TuneProblem;
using sltune::tune::TuneResult;

constexpr int kD = Design::kSize;

const TuneProblem& Tiny() {
  static const TuneProblem p =
      sltune::io::load_tune_problem(sltune::test::source_path("tests/data/tiny_tune.yaml"));
  return p;
}

Design MakeDesign(std::initializer_list<double> v) {
  Design d;
  int i = 0;
  for (double x : v) d[i++] = x;
  return d;
}

double Margin21(const Design& d, double k1, double k2) {
  return (k2 + d.alpha_d) * (k1 + d.alpha_d * d.k2d) - d.k1d * d.alpha_d;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool SameDesign(const Design& a, const Design& b) {
  for (int k = 0; k < kD; ++k)
    if (!SameBits(a[k], b[k])) return false;
  return true;
}

// A space with log and linear parameters and one fixed parameter (alpha2 = 0.3).
DesignSpace MixedSpace() {
  DesignSpace s;
  const double lo[kD] = {0.1, 0.2, 0.0, 0, 0.01, 0.5, 0.0};
  const double hi[kD] = {20, 10, 5.0, 0, 15, 8, 4.0};
  const bool log[kD] = {true, true, false, false, true, true, false};
  for (int k = 0; k < kD; ++k) s.p[k] = {false, 0, lo[k], hi[k], log[k]};
  s.p[3] = {true, 0.3, 0, 0, true};
  s.start = s.project(MakeDesign({1, 1.2, 1.5, 0.2, 1.5, 1, 1}));
  s.start_given = true;
  return s;
}

TEST(DesignSpace, FreeParametersSkipTheFixedOnes) {
  const DesignSpace s = MixedSpace();
  EXPECT_EQ(s.free(), (std::vector<int>{0, 1, 2, 4, 5, 6}));
  EXPECT_EQ(s.start.alpha2, 0.3);
}

TEST(DesignSpace, FromXInvertsToX) {
  for (const DesignSpace& s : {MixedSpace(), Tiny().space}) {
    for (const Design& d : {MakeDesign({1, 1.2, 1.5, 0.3, 1.5, 1, 1}),
                            MakeDesign({15.5, 0.25, 0.01, 0.3, 7.25, 3.5, 0.125})}) {
      const std::vector<double> x = s.to_x(d);
      ASSERT_EQ(x.size(), s.free().size());
      const Design back = s.from_x(x.data());
      for (int k : s.free()) EXPECT_NEAR(back[k], d[k], 1e-14 * std::abs(d[k])) << Design::kNames[k];
    }
  }
}

TEST(DesignSpace, FixedParametersKeepTheirValue) {
  const DesignSpace s = MixedSpace();
  const std::vector<double> x = s.to_x(MakeDesign({2, 2, 2, 2, 2, 2, 2}));
  EXPECT_EQ(s.from_x(x.data()).alpha2, 0.3);
  EXPECT_EQ(s.project(MakeDesign({2, 2, 2, 2, 2, 2, 2})).alpha2, 0.3);
}

TEST(DesignSpace, FixedParameterFromAProblemFileKeepsItsValue) {
  // Without a start point: the space as loaded must still map x to designs with alpha2 = 0.3.
  std::string text = std::string(
      "name: fixed\nplant:\n  model: ppr\n  true: {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}\n"
      "  nominal: {m1: 4, m2: 8, m3: 12, J3: 1.7, l: 0.8}\n"
      "simulation: {step: 0.05, horizon: 2}\n"
      "cases:\n  - name: hold\n    reference: {x: {constant: 1}, y: {constant: 2}, theta: {constant: 1}}\n"
      "    gains: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}\n"
      "uncertainty: {include: [true]}\n"
      "design:\n  k1d: {min: 0.1, max: 20}\n  k2d: {min: 0.1, max: 20}\n"
      "  alpha1: {min: 0.01, max: 20}\n  alpha2: {fixed: 0.3}\n  alpha_d: {min: 0.01, max: 20}\n"
      "  k1_0: {min: 0.1, max: 20}\n  k2_0: {min: 0.1, max: 20}\n");
  const TuneProblem p = sltune::io::load_tune_problem_text(text, "fixed.yaml");
  ASSERT_TRUE(p.space.p[3].fixed);
  EXPECT_EQ(p.space.p[3].value, 0.3);
  const std::vector<double> x = p.space.to_x(MakeDesign({2, 2, 2, 2, 2, 2, 2}));
  EXPECT_EQ(p.space.from_x(x.data()).alpha2, 0.3);

  // tune() keeps it at 0.3 too.
  TuneOptions o = p.options;
  o.max_evals = 5;
  o.threads = 1;
  const TuneResult r = sltune::tune::tune(p, o);
  ASSERT_EQ(r.designs.size(), 1u);
  EXPECT_EQ(r.designs[0].alpha2, 0.3);
}

TEST(DesignSpace, BoundsInXSpace) {
  const DesignSpace s = MixedSpace();
  const std::vector<double> lo = s.lower(), hi = s.upper();
  const std::vector<int> f = s.free();
  ASSERT_EQ(lo.size(), f.size());
  ASSERT_EQ(hi.size(), f.size());
  for (size_t j = 0; j < f.size(); ++j) {
    const auto& p = s.p[f[j]];
    SCOPED_TRACE(std::string(Design::kNames[f[j]]));
    EXPECT_EQ(lo[j], p.log ? std::log(p.lo) : p.lo);
    EXPECT_EQ(hi[j], p.log ? std::log(p.hi) : p.hi);
  }
  const DesignSpace& t = Tiny().space;
  ASSERT_EQ(t.free().size(), 7u);
  for (int k = 0; k < kD; ++k) {
    EXPECT_TRUE(t.p[k].log);
    EXPECT_NEAR(t.lower()[k], std::log(t.p[k].lo), 1e-15);
    EXPECT_NEAR(t.upper()[k], std::log(t.p[k].hi), 1e-15);
  }
}

TEST(DesignSpace, DvalueDxIsTheDerivativeOfFromX) {
  const DesignSpace s = MixedSpace();
  const Design d = MakeDesign({1.7, 0.9, 2.5, 0.3, 3.0, 1.1, 0.6});
  const std::vector<double> x = s.to_x(d);
  for (size_t j = 0; j < x.size(); ++j) {
    std::vector<double> up = x, down = x;
    const double h = 1e-6;
    up[j] += h;
    down[j] -= h;
    const int k = s.free()[j];
    const double fd = (s.from_x(up.data())[k] - s.from_x(down.data())[k]) / (2 * h);
    EXPECT_NEAR(s.dvalue_dx(static_cast<int>(j), d), fd, 1e-7 * std::max(1.0, std::abs(fd)))
        << Design::kNames[k];
  }
}

TEST(DesignSpace, ProjectAndContains) {
  const DesignSpace s = MixedSpace();
  const Design out = MakeDesign({100, 0.01, -1, 0.2, 1, 1, 1});
  EXPECT_FALSE(s.contains(out));
  const Design in = s.project(out);
  EXPECT_TRUE(s.contains(in));
  EXPECT_EQ(in.k1d, 20.0);
  EXPECT_EQ(in.k2d, 0.2);
  EXPECT_EQ(in.alpha1, 0.0);
  EXPECT_TRUE(s.contains(s.start));
}

// The optimiser searches ln x; exp(ln 100) is 100.00000000000004, past a maximum of 100 by the
// rounding alone. The design a tune reports is on the bound; inside the box it is from_x's bits.
TEST(DesignSpace, DesignAtPutsAValuePastItsBoundByRoundingOnTheBound) {
  DesignSpace s;
  for (auto& p : s.p) p = {false, 0, 0.1, 100, true};
  const std::vector<double> hi = s.upper();
  ASSERT_GT(s.from_x(hi.data()).k1d, 100.0);
  EXPECT_LT(s.from_x(hi.data()).k1d - 100, 1e-13);
  const Design at = s.design_at(hi.data());
  for (int k = 0; k < kD; ++k) EXPECT_EQ(at[k], 100.0) << k;
  std::vector<double> inside(kD, std::log(3.7));
  EXPECT_TRUE(SameDesign(s.design_at(inside.data()), s.from_x(inside.data())));
}

// at_bounds: a free parameter within 1e-3 of the width of its box, measured on the parameter's
// own scale (ln x for a log-scaled one), of a bound is on it; one 2e-3 away is not.
TEST(AtBounds, WithinOneThousandthOfTheBoxOnTheParametersScale) {
  const DesignSpace s = MixedSpace();  // k1d log [0.1, 20], k2d log [0.2, 10], alpha1 linear
                                       // [0, 5], alpha2 fixed, alpha_d log [0.01, 15], k1_0 log
                                       // [0.5, 8], k2_0 linear [0, 4]
  const double w1 = std::log(20 / 0.1), w2 = std::log(10 / 0.2), wd = std::log(15 / 0.01);
  TuneResult r;
  r.case_names = {"", ""};
  Design a = MakeDesign({20 * std::exp(-0.9e-3 * w1),   // log, 0.9e-3 below max: on it
                         0.2 * std::exp(2e-3 * w2),     // log, 2e-3 above min: not
                         5 - 0.9e-3 * 5,                // linear, 0.9e-3 below max: on it
                         0.3,                           // fixed: never
                         0.01 * std::exp(0.5e-3 * wd),  // log, 0.5e-3 above min: on it
                         2,                             // inside
                         2e-3 * 4});                    // linear, 2e-3 above min (0): not
  // On a linear scale the k1d below would be within 1e-3 of its minimum; on its log scale it
  // is 0.031 of the box away.
  Design b = MakeDesign({0.1 + 0.9e-3 * (20 - 0.1), 1, 1, 0.3, 1, 2, 0.9e-3 * 4});
  r.designs = {a, b};
  const std::vector<sltune::tune::AtBound> got = sltune::tune::at_bounds(s, r);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].name(), "k1d");
  EXPECT_TRUE(got[0].upper);
  EXPECT_EQ(got[0].value, a.k1d);
  EXPECT_EQ(got[1].name(), "alpha1");
  EXPECT_TRUE(got[1].upper);
  EXPECT_EQ(got[2].name(), "alpha_d");
  EXPECT_FALSE(got[2].upper);
  EXPECT_EQ(got[3].name(), "k2_0");  // design b's: linear, 0.9e-3 of the box above its minimum
  EXPECT_FALSE(got[3].upper);
  EXPECT_EQ(got[3].value, b.k2_0);
  for (const auto& g : got) EXPECT_EQ(g.case_name, "");

  // Per case, each names its case; a value exactly on a bound is on it.
  r.case_names = {"wave", "hold"};
  r.designs = {s.start, s.start};
  r.designs[1].k2d = 10;
  const std::vector<sltune::tune::AtBound> per_case = sltune::tune::at_bounds(s, r);
  ASSERT_EQ(per_case.size(), 1u);
  EXPECT_EQ(per_case[0].case_name, "hold");
  EXPECT_EQ(per_case[0].name(), "k2d");
  EXPECT_TRUE(per_case[0].upper);
  EXPECT_EQ(per_case[0].value, 10.0);
}

// The largest margin over the box by brute force: every corner of (k1d, k2d, k1_0, k2_0)
// (alpha1, alpha2 do not enter) and a fine grid in alpha_d that includes both ends.
double BruteForceMaxMargin(const DesignSpace& s) {
  auto values = [&](int k) {
    return s.p[k].fixed ? std::vector<double>{s.p[k].value} : std::vector<double>{s.p[k].lo, s.p[k].hi};
  };
  std::vector<double> ads;
  if (s.p[4].fixed) {
    ads = {s.p[4].value};
  } else {
    const int n = 2000;
    for (int i = 0; i <= n; ++i) ads.push_back(s.p[4].lo + (s.p[4].hi - s.p[4].lo) * i / n);
    ads.back() = s.p[4].hi;
  }
  double best = -INFINITY;
  Design d = s.start;
  for (double k1d : values(0))
    for (double k2d : values(1))
      for (double k1 : values(5))
        for (double k2 : values(6))
          for (double ad : ads) {
            d.k1d = k1d;
            d.k2d = k2d;
            d.alpha_d = ad;
            best = std::max(best, Margin21(d, k1, k2));
          }
  return best;
}

TEST(DesignSpace, MaxCondition21MarginIsTheMaximumOverTheBox) {
  std::vector<DesignSpace> spaces{MixedSpace(), Tiny().space};
  DesignSpace s = Tiny().space;
  s.p[4] = {true, 10.0, 0, 0, true};  // alpha_d fixed large
  s.p[0] = {false, 0, 50.0, 200.0, true};
  spaces.push_back(s);
  s.p[0] = {false, 0, 1000.0, 2000.0, true};  // no design of this box meets (21)
  spaces.push_back(s);
  s = Tiny().space;
  s.p[0] = {false, 0, 5.0, 8.0, true};  // k1d large: the margin dips inside the alpha_d range
  s.p[1] = {false, 0, 0.1, 0.3, true};
  s.p[5] = {false, 0, 0.1, 0.2, true};
  s.p[6] = {false, 0, 0.1, 0.2, true};
  s.p[4] = {false, 0, 0.01, 3.0, false};
  spaces.push_back(s);
  for (size_t i = 0; i < spaces.size(); ++i) {
    const double brute = BruteForceMaxMargin(spaces[i]);
    EXPECT_NEAR(spaces[i].max_condition21_margin(), brute, 1e-12 * std::max(1.0, std::abs(brute)))
        << "box " << i;
  }
  EXPECT_LT(spaces[3].max_condition21_margin(), 0);
}

// ---------------------------------------------------------------------------------------------
// tune().

TuneOptions Options(int max_evals = 40, int threads = 2) {
  TuneOptions o = Tiny().options;
  o.max_evals = max_evals;
  o.threads = threads;
  return o;
}

// The start point and its evaluation, computed the way tune() describes it: the space's start
// (or the first case's gains), scored on the training plants against the problem's own gains.
struct Start {
  Design design;
  sltune::eval::Evaluation eval;
};

Start StartOf(const TuneProblem& p, const std::vector<int>& cases = {}) {
  sltune::eval::Evaluator ev(p.sim, p.eval, sltune::eval::training_plants(p.sim, p.eval.uncertainty),
                             cases, 1);
  std::vector<Design> own;
  for (const auto& c : p.sim.cases) own.push_back(c.design);
  ev.set_reference(own);
  const int first = cases.empty() ? 0 : cases[0];
  Start s;
  s.design = p.space.project(p.space.start_given ? p.space.start : p.sim.cases[first].design);
  s.eval = ev.evaluate(s.design);
  return s;
}

// Re-scores `d` with a fresh evaluator (as StartOf).
sltune::eval::Evaluation Score(const TuneProblem& p, const Design& d) {
  sltune::eval::Evaluator ev(p.sim, p.eval, sltune::eval::training_plants(p.sim, p.eval.uncertainty),
                             {}, 2);
  std::vector<Design> own;
  for (const auto& c : p.sim.cases) own.push_back(c.design);
  ev.set_reference(own);
  return ev.evaluate(d);
}

// `bitwise`: the best point was scored without gradients, so a fresh value-only evaluation
// must reproduce its objective exactly (with gradients, to rounding).
void ExpectSane(const TuneProblem& p, const TuneResult& r, const Start& start, bool bitwise = true) {
  ASSERT_EQ(r.designs.size(), 1u);
  ASSERT_EQ(r.objectives.size(), 1u);
  ASSERT_EQ(r.evaluations.size(), 1u);
  EXPECT_TRUE(std::isfinite(r.objectives[0]));
  EXPECT_LE(r.objectives[0], start.eval.objective);
  EXPECT_TRUE(r.feasible()) << r.brief();
  EXPECT_TRUE(p.space.contains(r.designs[0]));
  EXPECT_TRUE(SameBits(r.evaluations[0].objective, r.objectives[0]));
  EXPECT_GT(Margin21(r.designs[0], r.designs[0].k1_0, r.designs[0].k2_0),
            p.eval.constraints.condition21_margin);
  EXPECT_FALSE(r.interrupted);
  // The reported objective is what the design scores.
  const double again = Score(p, r.designs[0]).objective;
  if (bitwise) {
    EXPECT_TRUE(SameBits(again, r.objectives[0])) << again << " vs " << r.objectives[0];
  } else {
    EXPECT_NEAR(again, r.objectives[0], 1e-12 * std::abs(r.objectives[0]));
  }
}

TEST(Tune, CobylaImprovesOnTheStartAndMeetsTheConstraints) {
  const TuneProblem& p = Tiny();
  const Start start = StartOf(p);
  ASSERT_TRUE(start.eval.feasible(1e-6)) << "the start of tiny_tune.yaml should be feasible";
  const TuneOptions o = Options();
  ASSERT_EQ(o.stages, std::vector<std::string>{"nlopt:LN_COBYLA"});
  std::vector<int> seen;
  const TuneResult r =
      sltune::tune::tune(p, o, [&](const sltune::tune::Progress& pr) { seen.push_back(pr.evals); });
  ExpectSane(p, r, start);
  EXPECT_LT(r.objectives[0], start.eval.objective) << "40 COBYLA steps should improve on the start";
  EXPECT_GT(r.evals, 1);
  EXPECT_LE(r.evals, o.max_evals + 1);
  ASSERT_EQ(r.history.size(), 1u);
  ASSERT_EQ(static_cast<int>(r.history[0].size()), r.evals);
  EXPECT_TRUE(SameBits(r.history[0][0].value, start.eval.objective));
  // Progress reports every evaluation, in order; the best feasible value never increases.
  EXPECT_EQ(static_cast<int>(seen.size()), r.evals);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], static_cast<int>(i) + 1);
  for (size_t i = 1; i < r.history[0].size(); ++i)
    if (r.history[0][i - 1].feasible) {
      EXPECT_LE(r.history[0][i].best, r.history[0][i - 1].best);
    }
  EXPECT_TRUE(SameBits(r.history[0].back().best, r.objectives[0]));
  EXPECT_EQ(r.terminations.size(), 1u);
  EXPECT_NE(r.brief().find("objective"), std::string::npos);
}

TEST(Tune, SameSeedGivesTheSameBits) {
  const TuneResult a = sltune::tune::tune(Tiny(), Options());
  const TuneResult b = sltune::tune::tune(Tiny(), Options());
  ASSERT_EQ(a.designs.size(), 1u);
  ASSERT_EQ(b.designs.size(), 1u);
  EXPECT_TRUE(SameDesign(a.designs[0], b.designs[0]));
  EXPECT_TRUE(SameBits(a.objectives[0], b.objectives[0]));
  EXPECT_EQ(a.evals, b.evals);
}

TEST(Tune, OneAndTwoThreadsGiveTheSameBits) {
  for (const auto& stages : {std::vector<std::string>{"nlopt:LN_COBYLA"},
                             std::vector<std::string>{"nlopt:GN_ISRES", "nlopt:LN_COBYLA"},
                             std::vector<std::string>{"nlopt:LD_SLSQP"}}) {
    SCOPED_TRACE(stages[0]);
    TuneOptions one = Options(25, 1), two = Options(25, 2);
    one.stages = two.stages = stages;
    const TuneResult a = sltune::tune::tune(Tiny(), one), b = sltune::tune::tune(Tiny(), two);
    ASSERT_EQ(a.designs.size(), 1u);
    ASSERT_EQ(b.designs.size(), 1u);
    EXPECT_TRUE(SameDesign(a.designs[0], b.designs[0]));
    EXPECT_TRUE(SameBits(a.objectives[0], b.objectives[0]));
    EXPECT_EQ(a.evals, b.evals);
    ASSERT_EQ(a.history[0].size(), b.history[0].size());
    for (size_t i = 0; i < a.history[0].size(); ++i)
      EXPECT_TRUE(SameBits(a.history[0][i].value, b.history[0][i].value)) << i;
  }
}

// Every algorithm validate() lets through runs (inside AUGLAG when it takes only bounds).
class EveryNlopt : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryNlopt, RunsAndIsNoWorseThanTheStart) {
  TuneProblem p = Tiny();
  TuneOptions o = Options(20);
  o.stages = {"nlopt:" + GetParam()};
  // MMA, CCSAQ and a global stage alone are refused with peak limits: run them without.
  const bool refused = GetParam() == "LD_MMA" || GetParam() == "LD_CCSAQ" || GetParam()[0] == 'G';
  EXPECT_EQ(sltune::tune::pipeline_error(o.stages, p.eval).empty(), !refused);
  if (refused) {
    EXPECT_THROW(o.validate(p.space, p.eval), sltune::ConfigError);
    p.eval.constraints.peak_u_relative = 0;
  }
  const Start start = StartOf(p);
  ASSERT_NO_THROW(o.validate(p.space, p.eval));
  const TuneResult r = sltune::tune::tune(p, o);
  ExpectSane(p, r, start, GetParam().rfind("LD_", 0) != 0);
  EXPECT_GT(r.evals, 1) << r.terminations.at(0);
  ASSERT_EQ(r.terminations.size(), 1u);
  EXPECT_EQ(r.terminations[0].find("failed"), std::string::npos) << r.terminations[0];
}

INSTANTIATE_TEST_SUITE_P(Tune, EveryNlopt, ::testing::ValuesIn(sltune::tune::detail::nlopt_supported()),
                         [](const auto& info) { return info.param; });

TEST(Tune, PipelineRunsEveryStage) {
  const TuneProblem& p = Tiny();
  const Start start = StartOf(p);
  TuneOptions o = Options(20);
  o.stages = {"nlopt:GN_ISRES", "nlopt:LN_COBYLA"};
  const TuneResult r = sltune::tune::tune(p, o);
  ExpectSane(p, r, start);
  ASSERT_EQ(r.terminations.size(), 2u);
  EXPECT_EQ(r.terminations[0].rfind("nlopt:GN_ISRES", 0), 0u);
  EXPECT_EQ(r.terminations[1].rfind("nlopt:LN_COBYLA", 0), 0u);
  bool stage0 = false, stage1 = false;
  for (const auto& h : r.history[0]) {
    stage0 = stage0 || h.stage == 0;
    stage1 = stage1 || h.stage == 1;
  }
  EXPECT_TRUE(stage0);
  EXPECT_TRUE(stage1);
  EXPECT_LE(r.evals, 2 * o.max_evals + 1);
}

// The stall rule: a local stage ends at the first evaluation after which its best feasible
// objective has fallen by no more than stall_rel over the last stall_evals evaluations; up to
// there the run is the one without the rule, evaluation for evaluation.
TEST(Tune, AStalledStageStopsAtTheFirstWindowWithoutGain) {
  const TuneProblem& p = Tiny();
  ASSERT_TRUE(StartOf(p).eval.feasible(1e-6));
  TuneOptions o = Options(400);
  o.xtol_rel = o.ftol_rel = 0;  // the rule alone ends the stage
  const TuneResult free_run = sltune::tune::tune(p, o);
  o.stall_evals = 12;
  o.stall_rel = 1e-3;
  const TuneResult r = sltune::tune::tune(p, o);
  ASSERT_EQ(r.terminations.size(), 1u);
  EXPECT_NE(r.terminations[0].find("stalled"), std::string::npos) << r.terminations[0];
  const auto& h = r.history[0];
  const auto& f = free_run.history[0];
  ASSERT_LT(h.size(), f.size()) << free_run.terminations[0];
  for (size_t i = 0; i < h.size(); ++i) EXPECT_TRUE(SameBits(h[i].value, f[i].value)) << i;
  // Entry 0 is the start; the stage's evaluations are 1.. (every best is feasible: the start is).
  auto stalled_at = [&](size_t i) {  // after the stage's evaluation at history index i
    const size_t w = static_cast<size_t>(o.stall_evals);
    return i >= w + 1 && h[i].best >= h[i - w].best - o.stall_rel * std::abs(h[i - w].best);
  };
  EXPECT_TRUE(stalled_at(h.size() - 1));
  for (size_t i = 1; i + 1 < h.size(); ++i) EXPECT_FALSE(stalled_at(i)) << i;
  EXPECT_TRUE(SameBits(r.objectives[0], h.back().best));
}

TEST(Tune, MultistartRuns) {
  const TuneProblem& p = Tiny();
  const Start start = StartOf(p);
  TuneOptions o = Options(30);
  o.multistart = 3;
  const TuneResult r = sltune::tune::tune(p, o);
  ExpectSane(p, r, start);
}

TEST(Tune, CeresDoesNotIncreaseTheObjective) {
  const TuneProblem& p = Tiny();
  ASSERT_TRUE(p.eval.objective.aggregation.is_sum_of_squares());
  const Start start = StartOf(p);
  TuneOptions o = Options(5);
  o.stages = {"ceres"};
  const TuneResult r = sltune::tune::tune(p, o);
  ExpectSane(p, r, start);
  ASSERT_EQ(r.terminations.size(), 1u);
  EXPECT_EQ(r.terminations[0].find("violates"), std::string::npos) << r.terminations[0];
  EXPECT_EQ(r.terminations[0].find("FAILURE"), std::string::npos) << r.terminations[0];
  EXPECT_GT(r.evals, 1) << r.terminations[0];
}

TEST(Tune, StopFlagSetBeforeTheRunInterrupts) {
  const TuneProblem& p = Tiny();
  std::atomic<bool> stop{true};
  const TuneResult r = sltune::tune::tune(p, Options(), {}, &stop);
  EXPECT_TRUE(r.interrupted);
  ASSERT_EQ(r.designs.size(), 1u);
  ASSERT_EQ(r.objectives.size(), 1u);
  EXPECT_TRUE(std::isfinite(r.objectives[0]));
  EXPECT_LE(r.evals, 1);
  EXPECT_NE(r.brief().find("interrupted"), std::string::npos);
}

TEST(Tune, PerCaseGivesOneDesignPerCase) {
  const TuneProblem& p = Tiny();
  TuneOptions o = Options(15);
  o.per_case = true;
  const TuneResult r = sltune::tune::tune(p, o);
  ASSERT_EQ(r.designs.size(), p.sim.cases.size());
  ASSERT_EQ(r.objectives.size(), p.sim.cases.size());
  ASSERT_EQ(r.evaluations.size(), p.sim.cases.size());
  ASSERT_EQ(r.case_names.size(), p.sim.cases.size());
  for (size_t c = 0; c < p.sim.cases.size(); ++c) {
    SCOPED_TRACE(p.sim.cases[c].name);
    EXPECT_EQ(r.case_names[c], p.sim.cases[c].name);
    EXPECT_TRUE(p.space.contains(r.designs[c]));
    EXPECT_TRUE(std::isfinite(r.objectives[c]));
    const Start start = StartOf(p, {static_cast<int>(c)});
    EXPECT_LE(r.objectives[c], start.eval.objective);
    // Each design is scored on its own case only.
    for (const auto& j : r.evaluations[c].jobs) EXPECT_EQ(j.case_index, static_cast<int>(c));
  }
}

// ---------------------------------------------------------------------------------------------
// Options.

::testing::AssertionResult Rejects(const TuneOptions& o, const DesignSpace& s,
                                   const sltune::eval::EvalSpec& spec, const std::string& phrase) {
  try {
    o.validate(s, spec, "opts");
  } catch (const sltune::ConfigError& e) {
    const std::string what = e.what();
    if (what.rfind("opts: ", 0) != 0)
      return ::testing::AssertionFailure() << "message \"" << what << "\" does not start with \"opts: \"";
    if (what.find(phrase) == std::string::npos)
      return ::testing::AssertionFailure() << "message \"" << what << "\" does not name \"" << phrase << "\"";
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "validate() accepted the options";
}

TEST(TuneOptions, TinyProblemOptionsAreValid) {
  EXPECT_NO_THROW(Options().validate(Tiny().space, Tiny().eval));
}

TEST(TuneOptions, CeresWithWorstIsRejected) {
  TuneOptions o = Options();
  o.stages = {"ceres"};
  sltune::eval::EvalSpec spec = Tiny().eval;
  spec.objective.aggregation = {sltune::eval::AggKind::kWorst, 0};
  EXPECT_TRUE(Rejects(o, Tiny().space, spec, "worst"));
  EXPECT_THROW(sltune::tune::tune(TuneProblem{Tiny().sim, spec, Tiny().space, o}, o),
               sltune::ConfigError);
}

TEST(TuneOptions, UnknownAlgorithmIsRejected) {
  TuneOptions o = Options();
  o.stages = {"nlopt:LN_NOPE"};
  EXPECT_TRUE(Rejects(o, Tiny().space, Tiny().eval, "nlopt:LN_NOPE"));
  o.stages = {"LN_COBYLA"};
  EXPECT_TRUE(Rejects(o, Tiny().space, Tiny().eval, "unknown optimiser"));
  EXPECT_FALSE(sltune::tune::detail::nlopt_known("LN_NOPE"));
  EXPECT_TRUE(sltune::tune::detail::nlopt_known("LN_COBYLA"));
}

// NLopt algorithms that the back-end cannot run: AUGLAG and MLSL need a sub-optimiser of their
// own (inside AUGLAG they fail or crash), LN_NEWUOA and LN_NEWUOA_BOUND leave the bounds, the
// others are not in the NLopt library linked.
TEST(TuneOptions, AlgorithmsTheBackEndCannotRunAreRejected) {
  for (const char* name : {"AUGLAG", "AUGLAG_EQ", "LN_AUGLAG", "LD_AUGLAG", "LN_AUGLAG_EQ",
                           "LD_AUGLAG_EQ", "G_MLSL", "G_MLSL_LDS", "GN_MLSL", "GD_MLSL",
                           "GN_MLSL_LDS", "GD_MLSL_LDS", "LN_NEWUOA", "LN_NEWUOA_BOUND",
                           "GD_STOGO", "GD_STOGO_RAND", "GN_AGS", "LD_LBFGS_NOCEDAL"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(sltune::tune::detail::nlopt_known(name));
    TuneOptions o = Options();
    o.stages = {"nlopt:LN_COBYLA", std::string("nlopt:") + name};
    const std::string named = "optimizer: NLopt algorithm 'nlopt:" + std::string(name) + "'";
    EXPECT_TRUE(Rejects(o, Tiny().space, Tiny().eval, named + " is not supported"));
    EXPECT_TRUE(Rejects(o, Tiny().space, Tiny().eval, "LN_COBYLA, LN_NELDERMEAD, LN_SBPLX"));
    EXPECT_THROW(sltune::tune::tune(TuneProblem{Tiny().sim, Tiny().eval, Tiny().space, o}, o),
                 sltune::ConfigError);
  }
}

TEST(TuneOptions, BoundsThatExcludeCondition21AreRejected) {
  sltune::eval::EvalSpec spec = Tiny().eval;
  spec.constraints.condition21_margin = 1e9;
  EXPECT_TRUE(Rejects(Options(), Tiny().space, spec, "condition (21)"));
}

TEST(TuneOptions, MissingDesignSectionIsRejected) {
  EXPECT_TRUE(Rejects(Options(), DesignSpace{}, Tiny().eval, "'design' section"));
}

TEST(TuneOptions, ZeroEvaluationsAreRejected) {
  TuneOptions o = Options();
  o.max_evals = 0;
  EXPECT_TRUE(Rejects(o, Tiny().space, Tiny().eval, "max_evals"));
}

TEST(TuneOptions, NoStagesAreRejected) {
  TuneOptions o = Options();
  o.stages.clear();
  EXPECT_TRUE(Rejects(o, Tiny().space, Tiny().eval, "optimizer"));
}

TEST(TuneOptions, RestartsNeedHeldOutPlants) {
  TuneOptions o = Options();
  o.restarts = 3;
  ASSERT_TRUE(Tiny().eval.uncertainty.holdout.empty());
  EXPECT_TRUE(Rejects(o, Tiny().space, Tiny().eval, "uncertainty.holdout"));
  o.restarts = 0;
  EXPECT_TRUE(Rejects(o, Tiny().space, Tiny().eval, "restarts"));
}

// Every back-end the README lists, on tests/data/known_optimum.yaml: the model is exact and
// nothing disturbs or learns, so each coordinate's error obeys e'' + k2 e' + k1 e = 0 from
// e(0) = r, with ISE r^2 (k1 + k2^2) / (2 k1 k2). Its minimum over k1_0 in [0.5, 4], k2_0 in
// [0.5, 8] is at k1_0 = 4 (the bound), k2_0 = sqrt(4) = 2; the cost, ISE over the ISE of a robot
// that never moves (r^2 T, T = 12 s), is then 8 / (2 * 4 * 2 * 12) = 1/24.
struct KnownOptimumCase {
  const char* stage;
  int evals;
  double tol;  ///< relative, on k1_0 and k2_0
};
void PrintTo(const KnownOptimumCase& c, std::ostream* os) { *os << c.stage; }

class KnownOptimum : public testing::TestWithParam<KnownOptimumCase> {};

TEST_P(KnownOptimum, TheBackEndFindsTheClosedFormOptimum) {
  static const TuneProblem p =
      sltune::io::load_tune_problem(sltune::test::source_path("tests/data/known_optimum.yaml"));
  TuneOptions o = p.options;
  o.stages = {GetParam().stage};
  o.max_evals = GetParam().evals;
  o.threads = 1;
  const TuneResult r = sltune::tune::tune(p, o);
  ASSERT_TRUE(r.feasible()) << r.brief();
  const double tol = GetParam().tol;
  EXPECT_NEAR(r.designs[0].k1_0, 4.0, 4.0 * tol) << r.brief();
  EXPECT_NEAR(r.designs[0].k2_0, 2.0, 2.0 * tol) << r.brief();
  // RK4 at 10 ms and the trapezoidal ISE are this close to the continuous-time closed form.
  EXPECT_NEAR(r.objectives[0], 1.0 / 24, 1e-3 / 24 + (1.0 / 24) * tol * tol);
}

INSTANTIATE_TEST_SUITE_P(
    Tune, KnownOptimum,
    testing::Values(KnownOptimumCase{"ceres", 50, 0.01}, KnownOptimumCase{"nlopt:LD_SLSQP", 100, 0.01},
                    KnownOptimumCase{"nlopt:LD_MMA", 100, 0.01},
                    KnownOptimumCase{"nlopt:LN_COBYLA", 300, 0.01},
                    KnownOptimumCase{"nlopt:LN_BOBYQA", 300, 0.01},
                    KnownOptimumCase{"nlopt:LN_SBPLX", 300, 0.01},
                    KnownOptimumCase{"nlopt:GN_ISRES", 2000, 0.05},
                    KnownOptimumCase{"nlopt:GN_CRS2_LM", 1000, 0.02},
                    KnownOptimumCase{"nlopt:GN_DIRECT_L", 1000, 0.02}),
    [](const testing::TestParamInfo<KnownOptimumCase>& info) {
      std::string name = info.param.stage;
      for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return name;
    });

// tests/data/known_optimum.yaml with k1_0 and k2_0 in [0.5, 100]: its ISE r^2 (k1 + k2^2) /
// (2 k1 k2) is least over k2 at k2 = sqrt(k1), where it is r^2 / sqrt(k1), so the optimum is
// k1_0 = 100, on its maximum (whose ln the optimiser's exp turns into 100.00000000000004), and
// k2_0 = 10 inside the box.
TEST(Tune, AnOptimumOnABoundIsReportedOnItAndInsideTheBox) {
  TuneProblem p =
      sltune::io::load_tune_problem(sltune::test::source_path("tests/data/known_optimum.yaml"));
  p.space.p[5].hi = p.space.p[6].hi = 100;
  TuneOptions o = p.options;
  o.stages = {"nlopt:LD_SLSQP"};
  o.max_evals = 100;
  o.threads = 1;
  const TuneResult r = sltune::tune::tune(p, o);
  ASSERT_TRUE(r.feasible()) << r.brief();
  EXPECT_LE(r.designs[0].k1_0, 100.0);
  EXPECT_NEAR(r.designs[0].k1_0, 100, 0.1);
  EXPECT_NEAR(r.designs[0].k2_0, 10, 0.1);
  const std::vector<sltune::tune::AtBound> at = sltune::tune::at_bounds(p.space, r);
  ASSERT_EQ(at.size(), 1u);
  EXPECT_EQ(at[0].name(), "k1_0");
  EXPECT_TRUE(at[0].upper);
  EXPECT_EQ(at[0].value, r.designs[0].k1_0);
}

// Restarts: each a seeded run of the pipeline from a seeded start near the problem's; the one
// the held-out plants rate best is kept, and the held-out record says which and why.
TEST(Tune, RestartsKeepTheRunThatDoesBestOnTheHeldOutPlants) {
  TuneProblem p = Tiny();
  p.eval.uncertainty.holdout = {{sltune::eval::Sampling::kUniform, 6, 9, true}};
  TuneOptions o = Options(25);
  o.restarts = 3;
  const TuneResult r = sltune::tune::tune(p, o);
  ASSERT_EQ(r.holdout.size(), 1u);
  const auto& h = r.holdout[0];
  ASSERT_GE(h.restart_objectives.size(), 3u);
  ASSERT_EQ(h.restart_feasible.size(), h.restart_objectives.size());
  // The kept run is a feasible one with the lowest held-out objective (if any is feasible).
  bool any = false;
  double best = INFINITY;
  for (size_t k = 0; k < h.restart_objectives.size(); ++k)
    if (h.restart_feasible[k]) any = true, best = std::min(best, h.restart_objectives[k]);
  if (any) {
    EXPECT_TRUE(h.restart_feasible[h.chosen]);
    EXPECT_EQ(h.restart_objectives[h.chosen], best);
  }
  EXPECT_EQ(h.evaluation.objective, h.restart_objectives[h.chosen]);
  // The runs differ: their starts are seeded apart.
  EXPECT_NE(h.restart_objectives[0], h.restart_objectives[1]);
  // Bitwise the same at another thread count.
  o.threads = 1;
  const TuneResult one = sltune::tune::tune(p, o);
  for (int k = 0; k < Design::kSize; ++k) EXPECT_TRUE(SameBits(one.designs[0][k], r.designs[0][k]));
}

// The front: its point at the problem's own budget (1.5) is the problem's own tune, bit for bit;
// above it each budget starts from its smaller neighbour's design and never does worse on the
// training objective (it admits that design); below it, from the larger neighbour's, and a
// feasible result keeps to its budget. Returned in ascending order.
TEST(Tune, FrontIsAnchoredAtTheProblemsBudgetAndRelaxesAboveIt) {
  const TuneProblem& p = Tiny();
  ASSERT_EQ(p.eval.constraints.peak_u_relative, 1.5);
  const auto front = sltune::tune::tune_front(p, Options(25), {2.0, 1.2, 1.5, 1.8});
  ASSERT_EQ(front.size(), 4u);
  EXPECT_EQ(front[0].budget, 1.2);
  EXPECT_EQ(front[1].budget, 1.5);
  EXPECT_EQ(front[3].budget, 2.0);
  const TuneResult own = sltune::tune::tune(p, Options(25));
  EXPECT_TRUE(SameDesign(front[1].result.designs[0], own.designs[0]));
  EXPECT_TRUE(SameBits(front[1].result.objectives[0], own.objectives[0]));
  for (size_t k = 2; k < front.size(); ++k) {
    if (!front[k - 1].result.feasible()) continue;
    EXPECT_TRUE(front[k].result.feasible());
    EXPECT_LE(front[k].result.objectives[0], front[k - 1].result.objectives[0] * (1 + 1e-12));
  }
  if (front[0].result.feasible()) {
    for (double r : front[0].result.training_peak_ratio[0]) {
      if (!std::isnan(r)) {
        EXPECT_LE(r, 1.2 * (1 + 1e-6));
      }
    }
  }
  EXPECT_THROW(sltune::tune::tune_front(p, Options(5), {}), sltune::ConfigError);
}

// A front against settled error: the problem sets no allowance, so the loosest one is the anchor,
// the whole pipeline at that allowance bit for bit; a feasible point keeps its settled error
// within its allowance on the training plants, by an evaluation of its own at that allowance.
TEST(Tune, SettledFrontIsAnchoredAtTheLoosestAllowanceAndKeepsEach) {
  using sltune::tune::FrontOf;
  const TuneProblem& p = Tiny();
  ASSERT_EQ(p.eval.constraints.settled_rms_relative, 0.0);
  const auto front = sltune::tune::tune_front(p, Options(25), {3.0, 0.8, 1.2}, FrontOf::settled);
  ASSERT_EQ(front.size(), 3u);
  EXPECT_EQ(front[0].budget, 0.8);
  EXPECT_EQ(front[2].budget, 3.0);
  const TuneProblem loosest = sltune::tune::at_budget(p, FrontOf::settled, 3.0);
  EXPECT_EQ(loosest.eval.constraints.settled_rms_relative, 3.0);
  EXPECT_EQ(loosest.eval.constraints.peak_u_relative, p.eval.constraints.peak_u_relative);
  // The verdict's allowance: keeps its excess over a training one; alone, it stays unless the
  // budget is looser.
  TuneProblem q = p;
  q.eval.constraints.settled_rms_relative = 1.5;
  q.eval.constraints.settled_rms_unseen = 1.75;
  EXPECT_EQ(sltune::tune::at_budget(q, FrontOf::settled, 2.0).eval.constraints.settled_rms_unseen,
            2.25);
  q.eval.constraints.settled_rms_relative = 0;
  EXPECT_EQ(sltune::tune::at_budget(q, FrontOf::settled, 1.0).eval.constraints.settled_rms_unseen,
            1.75);
  EXPECT_EQ(sltune::tune::at_budget(q, FrontOf::settled, 2.0).eval.constraints.settled_rms_unseen,
            2.0);
  const TuneResult own = sltune::tune::tune(loosest, Options(25));
  EXPECT_TRUE(SameDesign(front[2].result.designs[0], own.designs[0]));
  int feasible = 0;
  for (const auto& point : front) {
    if (!point.result.feasible()) continue;
    ++feasible;
    const TuneProblem at = sltune::tune::at_budget(p, FrontOf::settled, point.budget);
    const auto e = Score(at, point.result.designs[0]);
    int rows = 0;
    for (size_t k = 0; k < e.constraints.size(); ++k)
      if (e.constraint_names[k].rfind("settled_rms:", 0) == 0) {
        ++rows;
        EXPECT_LE(e.constraints[k], sltune::tune::kFeasibilityTolerance) << e.constraint_names[k];
      }
    EXPECT_GT(rows, 0);
  }
  EXPECT_GT(feasible, 0);
}

}  // namespace

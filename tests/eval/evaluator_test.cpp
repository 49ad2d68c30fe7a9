// The Evaluator on a small tuning problem: 1 vs 2 threads bitwise, Jet gradients against finite
// differences, constraint gradients against condition (21) differentiated by hand, the
// least-squares form against the objective, and the reference normalisation.
#include "sltune/eval/evaluator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"

namespace {

using Design = sltune::control::Design<double>;
using sltune::eval::Evaluation;
using sltune::eval::Evaluator;

constexpr int kD = Design::kSize;

const sltune::tune::TuneProblem& Tiny() {
  static const sltune::tune::TuneProblem p =
      sltune::io::load_tune_problem(sltune::test::source_path("tests/data/tiny_tune.yaml"));
  return p;
}

std::vector<sltune::eval::PlantSample> Training(const sltune::tune::TuneProblem& p) {
  return sltune::eval::training_plants(p.sim, p.eval.uncertainty);
}

std::vector<Design> OwnGains(const sltune::tune::TuneProblem& p) {
  std::vector<Design> d;
  for (const auto& c : p.sim.cases) d.push_back(c.design);
  return d;
}

// A design away from the problem's gains (but stabilising), so that nothing is at a corner.
Design Probe() {
  Design d;
  d.k1d = 1.3;
  d.k2d = 1.7;
  d.alpha1 = 0.8;
  d.alpha2 = 0.35;
  d.alpha_d = 1.9;
  d.k1_0 = 1.4;
  d.k2_0 = 0.9;
  return d;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

template <class V>
bool SameBitsVec(const V& a, const V& b) {
  if (a.size() != b.size()) return false;
  for (int i = 0; i < a.size(); ++i)
    if (!SameBits(a(i), b(i))) return false;
  return true;
}

void ExpectBitwiseEqual(const Evaluation& a, const Evaluation& b) {
  EXPECT_TRUE(SameBits(a.objective, b.objective)) << a.objective << " vs " << b.objective;
  EXPECT_TRUE(SameBits(a.gradient, b.gradient));
  EXPECT_EQ(a.constraint_names, b.constraint_names);
  EXPECT_TRUE(SameBits(a.constraints, b.constraints));
  ASSERT_EQ(a.constraint_gradients.size(), b.constraint_gradients.size());
  for (size_t i = 0; i < a.constraint_gradients.size(); ++i)
    EXPECT_TRUE(SameBits(a.constraint_gradients[i], b.constraint_gradients[i])) << i;
  EXPECT_TRUE(SameBits(a.case_mode_cost, b.case_mode_cost));
  EXPECT_EQ(a.diverged, b.diverged);
  ASSERT_EQ(a.jobs.size(), b.jobs.size());
  for (size_t j = 0; j < a.jobs.size(); ++j) {
    SCOPED_TRACE("job " + std::to_string(j));
    const auto &x = a.jobs[j], &y = b.jobs[j];
    EXPECT_EQ(x.case_index, y.case_index);
    EXPECT_EQ(x.mode_index, y.mode_index);
    EXPECT_EQ(x.plant, y.plant);
    EXPECT_TRUE(SameBits(x.cost, y.cost));
    EXPECT_EQ(x.diverged, y.diverged);
    EXPECT_TRUE(SameBits(x.t_fail, y.t_fail));
    EXPECT_TRUE(SameBitsVec(x.ise, y.ise));
    EXPECT_TRUE(SameBitsVec(x.peak_u, y.peak_u));
    EXPECT_TRUE(SameBits(x.margin_min, y.margin_min));
  }
}

TEST(Evaluator, JobsAreCaseMajorOverModesAndPlants) {
  const auto& p = Tiny();
  const Evaluator ev(p.sim, p.eval, Training(p), {}, 1);
  const int nc = static_cast<int>(p.sim.cases.size());
  const int nm = static_cast<int>(p.eval.objective.modes.size());
  const int np = static_cast<int>(ev.plants().size());
  ASSERT_EQ(nc, 2);
  ASSERT_EQ(nm, 2);
  ASSERT_EQ(np, 5);  // include [true] + 4 Sobol plants
  EXPECT_EQ(ev.jobs(), nc * nm * np);
  const Evaluation e = ev.evaluate(Probe());
  ASSERT_EQ(static_cast<int>(e.jobs.size()), nc * nm * np);
  ASSERT_EQ(static_cast<int>(e.case_mode_cost.size()), nc * nm);
  int j = 0;
  for (int c = 0; c < nc; ++c)
    for (int m = 0; m < nm; ++m)
      for (int q = 0; q < np; ++q, ++j) {
        EXPECT_EQ(e.jobs[j].case_index, c);
        EXPECT_EQ(e.jobs[j].mode_index, m);
        EXPECT_EQ(e.jobs[j].plant, q);
      }
  // With the mean, the objective is the mean of the (case, mode) costs (equal case weights).
  double mean = 0;
  for (double v : e.case_mode_cost) mean += v / (nc * nm);
  EXPECT_NEAR(e.objective, mean, 1e-14 * std::abs(mean));
  EXPECT_TRUE(e.gradient.empty());
  EXPECT_TRUE(e.constraint_gradients.empty());
}

TEST(Evaluator, OneAndTwoThreadsAreBitwiseIdentical) {
  const auto& p = Tiny();
  for (const char* agg : {"mean", "cvar"}) {
    SCOPED_TRACE(agg);
    sltune::eval::EvalSpec spec = p.eval;
    if (std::string(agg) == "cvar")
      spec.objective.aggregation = {sltune::eval::AggKind::kCvar, 0.5};
    Evaluator one(p.sim, spec, Training(p), {}, 1), two(p.sim, spec, Training(p), {}, 2);
    EXPECT_EQ(one.threads(), 1);
    EXPECT_EQ(two.threads(), 2);
    one.set_reference(OwnGains(p));
    two.set_reference(OwnGains(p));
    for (const Design& d : {Probe(), p.space.start}) {
      ExpectBitwiseEqual(one.evaluate(d), two.evaluate(d));
      ExpectBitwiseEqual(one.evaluate(d, true), two.evaluate(d, true));
    }
    ExpectBitwiseEqual(one.evaluate_per_case(OwnGains(p)), two.evaluate_per_case(OwnGains(p)));
    // The same evaluator twice.
    ExpectBitwiseEqual(two.evaluate(Probe(), true), two.evaluate(Probe(), true));
  }
}

// The real loop's noise is a function of (seed, plant, case, sample, joint): the same bits at
// any thread count, with the delay and the drive on as well.
TEST(Evaluator, WithTheRealLoopOneAndTwoThreadsAreBitwiseIdentical) {
  sltune::tune::TuneProblem p = Tiny();
  auto& loop = p.sim.settings.loop;
  loop.delay = 1;
  loop.position_noise.assign(3, 1e-3);
  loop.velocity_noise.assign(3, 1e-2);
  loop.lag = 0.01;
  loop.rate_limit.assign(3, 1e3);
  Evaluator one(p.sim, p.eval, Training(p), {}, 1), two(p.sim, p.eval, Training(p), {}, 2);
  one.set_reference(OwnGains(p));
  two.set_reference(OwnGains(p));
  for (const Design& d : {Probe(), p.space.start}) {
    ExpectBitwiseEqual(one.evaluate(d), two.evaluate(d));
    ExpectBitwiseEqual(one.evaluate(d, true), two.evaluate(d, true));
  }
  // And the noise acts: the loop's cost is not the ideal one.
  Evaluator ideal(Tiny().sim, p.eval, Training(p), {}, 2);
  ideal.set_reference(OwnGains(p));
  EXPECT_NE(ideal.evaluate(Probe()).objective, two.evaluate(Probe()).objective);
}

TEST(Evaluator, GradientDoesNotChangeTheValues) {
  const auto& p = Tiny();
  const Evaluator ev(p.sim, p.eval, Training(p), {}, 2);
  const Evaluation v = ev.evaluate(Probe()), g = ev.evaluate(Probe(), true);
  // The Jet and the double rollouts may differ in the last bits (different code paths).
  EXPECT_NEAR(v.objective, g.objective, 1e-13 * v.objective);
  ASSERT_EQ(v.constraints.size(), g.constraints.size());
  for (size_t i = 0; i < v.constraints.size(); ++i)
    EXPECT_NEAR(v.constraints[i], g.constraints[i], 1e-12 * (1 + std::abs(v.constraints[i])));
  ASSERT_EQ(v.case_mode_cost.size(), g.case_mode_cost.size());
  for (size_t i = 0; i < v.case_mode_cost.size(); ++i)
    EXPECT_NEAR(v.case_mode_cost[i], g.case_mode_cost[i], 1e-13 * v.case_mode_cost[i]);
  ASSERT_EQ(g.gradient.size(), static_cast<size_t>(kD));
  ASSERT_EQ(g.constraint_gradients.size(), g.constraints.size());
}

// Central differences with a relative step; returns d f / d design[k] for every k.
template <class F>
std::vector<double> CentralDifference(const Design& d, F f, double rel = 1e-6) {
  std::vector<double> g(kD);
  for (int k = 0; k < kD; ++k) {
    const double h = rel * std::max(1.0, std::abs(d[k]));
    Design up = d, down = d;
    up[k] += h;
    down[k] -= h;
    g[k] = (f(up) - f(down)) / (up[k] - down[k]);
  }
  return g;
}

void ExpectGradientNear(const std::vector<double>& got, const std::vector<double>& want,
                        double rel_tol) {
  ASSERT_EQ(got.size(), want.size());
  double scale = 0;
  for (double w : want) scale = std::max(scale, std::abs(w));
  ASSERT_GT(scale, 0) << "the gradient is zero: nothing is tested";
  for (size_t k = 0; k < got.size(); ++k)
    EXPECT_NEAR(got[k], want[k], rel_tol * std::max(std::abs(want[k]), 1e-3 * scale))
        << Design::kNames[k];
}

TEST(Evaluator, JetGradientMatchesFiniteDifferences) {
  const auto& p = Tiny();
  for (const auto& agg : {sltune::eval::Aggregation{sltune::eval::AggKind::kMean, 0},
                          sltune::eval::Aggregation{sltune::eval::AggKind::kCvar, 0.5}}) {
    SCOPED_TRACE(agg.text());
    sltune::eval::EvalSpec spec = p.eval;
    spec.objective.aggregation = agg;
    spec.objective.effort_weight = {0.01, 0.01, 0.01};
    Evaluator ev(p.sim, spec, Training(p), {}, 2);
    ev.set_reference(OwnGains(p));
    for (const Design& d : {Probe(), p.space.start}) {
      const Evaluation e = ev.evaluate(d, true);
      ASSERT_EQ(e.diverged, 0) << "a diverged rollout has no gradient to test";
      const std::vector<double> fd =
          CentralDifference(d, [&](const Design& x) { return ev.evaluate(x).objective; });
      ExpectGradientNear(e.gradient, fd, 1e-4);
    }
  }
}

TEST(Evaluator, Condition21GradientIsTheAnalyticDerivative) {
  const auto& p = Tiny();
  const Evaluator ev(p.sim, p.eval, Training(p), {}, 1);
  const double required = p.eval.constraints.condition21_margin;
  ASSERT_GT(required, 0);
  for (Design d : {Probe(), p.space.start}) {
    const Evaluation e = ev.evaluate(d, true);
    const auto it = std::find(e.constraint_names.begin(), e.constraint_names.end(), "condition21");
    ASSERT_NE(it, e.constraint_names.end());
    const size_t i = static_cast<size_t>(it - e.constraint_names.begin());
    // g = (required - m) / max(1, required), m = (k2 + ad)(k1 + ad k2d) - k1d ad at (k1_0, k2_0).
    const double s = std::max(1.0, required);
    const double k1 = d.k1_0, k2 = d.k2_0, ad = d.alpha_d;
    const double m = (k2 + ad) * (k1 + ad * d.k2d) - d.k1d * ad;
    EXPECT_NEAR(e.constraints[i], (required - m) / s, 1e-14);
    std::vector<double> dm(kD, 0.0);
    dm[0] = -ad;                                            // k1d
    dm[1] = (k2 + ad) * ad;                                 // k2d
    dm[4] = (k1 + ad * d.k2d) + (k2 + ad) * d.k2d - d.k1d;  // alpha_d
    dm[5] = k2 + ad;                                        // k1_0
    dm[6] = k1 + ad * d.k2d;                                // k2_0
    ASSERT_EQ(e.constraint_gradients[i].size(), static_cast<size_t>(kD));
    for (int k = 0; k < kD; ++k)
      EXPECT_NEAR(e.constraint_gradients[i][k], -dm[k] / s, 1e-13) << Design::kNames[k];
  }
}

// Least squares: no peak limits, mean aggregation, unequal case weights and some effort.
sltune::eval::EvalSpec LeastSquaresSpec() {
  sltune::eval::EvalSpec spec = Tiny().eval;
  spec.objective.aggregation = {sltune::eval::AggKind::kMean, 0};
  spec.objective.effort_weight = {0.01, 0.02, 0.005};
  spec.objective.error_weight = {1.0, 2.0, 0.5};
  spec.objective.case_weight = {1.0, 3.0};
  spec.constraints.peak_u.clear();
  spec.constraints.peak_u_relative = 0;
  return spec;
}

TEST(Evaluator, HalfSumOfSquaredResidualsIsTheObjective) {
  const auto& p = Tiny();
  const Evaluator ev(p.sim, LeastSquaresSpec(), Training(p), {}, 2);
  const int R = ev.num_residuals();
  ASSERT_GT(R, 0);
  for (const Design& d : {Probe(), p.space.start}) {
    std::vector<double> r(R, NAN), J(static_cast<size_t>(R) * kD, NAN);
    ev.residuals(d, r.data(), J.data());
    double half = 0;
    for (double x : r) {
      ASSERT_TRUE(std::isfinite(x));
      half += 0.5 * x * x;
    }
    const Evaluation e = ev.evaluate(d, true);
    EXPECT_NEAR(half, e.objective, 1e-10 * e.objective);
    // Without the Jacobian, the same residuals.
    std::vector<double> r2(R, NAN);
    ev.residuals(d, r2.data(), nullptr);
    for (int i = 0; i < R; ++i) ASSERT_NEAR(r2[i], r[i], 1e-14 * (1 + std::abs(r[i]))) << i;
    // J^T r is the gradient of 1/2 |r|^2, i.e. of the objective.
    std::vector<double> jtr(kD, 0.0);
    for (int i = 0; i < R; ++i)
      for (int k = 0; k < kD; ++k) jtr[k] += J[static_cast<size_t>(i) * kD + k] * r[i];
    ExpectGradientNear(jtr, e.gradient, 1e-9);
  }
}

TEST(Evaluator, ResidualJacobianMatchesFiniteDifferences) {
  const auto& p = Tiny();
  const Evaluator ev(p.sim, LeastSquaresSpec(), Training(p), {}, 2);
  const int R = ev.num_residuals();
  const Design d = Probe();
  std::vector<double> r(R), J(static_cast<size_t>(R) * kD);
  ev.residuals(d, r.data(), J.data());
  for (int k = 0; k < kD; ++k) {
    SCOPED_TRACE(std::string(Design::kNames[k]));
    const double h = 1e-6 * std::max(1.0, std::abs(d[k]));
    Design up = d, down = d;
    up[k] += h;
    down[k] -= h;
    std::vector<double> ru(R), rd(R);
    ev.residuals(up, ru.data(), nullptr);
    ev.residuals(down, rd.data(), nullptr);
    double col_max = 0;
    for (int i = 0; i < R; ++i)
      col_max = std::max(col_max, std::abs(J[static_cast<size_t>(i) * kD + k]));
    ASSERT_GT(col_max, 0);
    // Every row (the whole column), to a tolerance relative to the column's largest entry.
    int checked = 0;
    for (int i = 0; i < R; ++i) {
      const double fd = (ru[i] - rd[i]) / (up[k] - down[k]);
      const double jac = J[static_cast<size_t>(i) * kD + k];
      ASSERT_NEAR(jac, fd, 1e-4 * std::max(std::abs(fd), 1e-2 * col_max)) << "row " << i;
      checked += jac != 0;
    }
    EXPECT_GT(checked, R / 10);
  }
}

TEST(Evaluator, ReferenceGainsCostOnePerConvergedCaseAndMode) {
  const auto& p = Tiny();
  ASSERT_TRUE(p.eval.objective.normalise_by_reference);
  Evaluator ev(p.sim, p.eval, Training(p), {}, 2);
  ev.set_reference(OwnGains(p));
  const Evaluation e = ev.evaluate_per_case(OwnGains(p));
  const int nm = static_cast<int>(p.eval.objective.modes.size());
  const int np = static_cast<int>(ev.plants().size());
  int checked = 0;
  for (size_t c = 0; c < p.sim.cases.size(); ++c)
    for (int m = 0; m < nm; ++m) {
      const int first = static_cast<int>(c * nm + m) * np;
      bool any_diverged = false;
      for (int q = 0; q < np; ++q) any_diverged = any_diverged || e.jobs[first + q].diverged;
      if (any_diverged) continue;
      ++checked;
      EXPECT_NEAR(e.case_mode_cost[c * nm + m], 1.0, 1e-12)
          << p.sim.cases[c].name << " " << sltune::sim::to_string(p.eval.objective.modes[m]);
    }
  EXPECT_GE(checked, 2) << "too few converged (case, mode) pairs to test";
}

TEST(Evaluator, ReferenceGainsCostOnePerCaseOverItsConvergedRuns) {
  const auto& p = Tiny();
  Evaluator ev(p.sim, p.eval, Training(p), {}, 2);
  ev.set_reference(OwnGains(p));
  const Evaluation e = ev.evaluate_per_case(OwnGains(p));
  for (size_t c = 0; c < p.sim.cases.size(); ++c) {
    double sum = 0;
    int n = 0;
    for (const auto& j : e.jobs)
      if (j.case_index == static_cast<int>(c) && !j.diverged) sum += j.cost, ++n;
    ASSERT_GT(n, 0) << p.sim.cases[c].name;
    EXPECT_NEAR(sum / n, 1.0, 1e-12) << p.sim.cases[c].name;
  }
}

// Relative peak limits: f x the largest peak of the reference gains over the plants of the
// (case, mode), or with peak_u_per_plant f x the reference's own peak on each plant; on an
// included plant (here the true one) always its own. Each stands kPeakLimitInset inside.
TEST(Evaluator, RelativePeakLimitsAreTheFactorTimesTheReferencePeaks) {
  const auto& p = Tiny();
  const double f = p.eval.constraints.peak_u_relative;
  ASSERT_GT(f, 0) << "tiny_tune.yaml should set constraints.peak_u_relative";
  const int n = p.sim.dof();
  for (bool per_plant : {false, true}) {
    SCOPED_TRACE(per_plant ? "per plant" : "largest over the plants");
    sltune::eval::EvalSpec spec = p.eval;
    spec.constraints.peak_u_per_plant = per_plant;
    Evaluator ev(p.sim, spec, Training(p), {}, 2);
    ev.set_reference(OwnGains(p));
    const Evaluation e = ev.evaluate_per_case(OwnGains(p));
    const int np = static_cast<int>(ev.plants().size());
    for (size_t first = 0; first < e.jobs.size(); first += np) {
      std::vector<double> largest(n, 0.0);
      bool all_converged = true;
      for (int q = 0; q < np; ++q) {
        const auto& j = e.jobs[first + q];
        all_converged = all_converged && !j.diverged;
        if (j.diverged) continue;
        for (int i = 0; i < n; ++i) largest[i] = std::max(largest[i], j.peak_u(i));
      }
      for (int q = 0; q < np; ++q) {
        const auto& j = e.jobs[first + q];
        for (int i = 0; i < n; ++i) {
          const bool own = (per_plant || ev.plants()[q].included) && !j.diverged;
          const double want =
              f * (1 - sltune::eval::kPeakLimitInset) * (own ? j.peak_u(i) : largest[i]);
          EXPECT_NEAR(ev.peak_limit(static_cast<int>(first) + q, i), want, 1e-14 * want)
              << "job " << first + q << " coordinate " << i;
        }
      }
      // The reference itself meets each of these peak constraints with 1/f - 1 to spare.
      if (!all_converged) continue;
      const auto& c = p.sim.cases[e.jobs[first].case_index];
      const auto mode = p.eval.objective.modes[e.jobs[first].mode_index];
      for (int i = 0; i < n; ++i) {
        const std::string name = "peak_u:" + c.name + ":" +
                                 std::string(sltune::sim::to_string(mode)) + ":" +
                                 p.sim.coordinates()[i];
        const auto it = std::find(e.constraint_names.begin(), e.constraint_names.end(), name);
        ASSERT_NE(it, e.constraint_names.end()) << name;
        EXPECT_NEAR(e.constraints[it - e.constraint_names.begin()],
                    1.0 / (f * (1 - sltune::eval::kPeakLimitInset)) - 1.0, 1e-12)
            << name;
      }
    }
  }
}

// A constraint plant ("role: constraint") enters no cost but is held to the peak limits, and its
// reference peaks raise the largest over the set; a stability plant does neither. The objective
// is the scored plants' alone, each peak constraint the largest peak over its limit recomputed
// from the runs, and its Jet gradient the finite difference (the constraint plants simulated as
// Jets too).
TEST(Evaluator, ConstraintPlantsMeetThePeakLimitsOutsideTheCost) {
  const auto& p = Tiny();
  const double f = p.eval.constraints.peak_u_relative * (1 - sltune::eval::kPeakLimitInset);
  const int n = p.sim.dof();
  std::vector<sltune::eval::PlantSample> alone, constraint = Training(p), stability = Training(p);
  for (size_t q = 0; q < constraint.size(); ++q) {
    if (q % 2 == 0) {
      alone.push_back(constraint[q]);
      continue;
    }
    constraint[q].scored = false;
    stability[q].scored = stability[q].limited = false;
  }
  Evaluator by_alone(p.sim, p.eval, alone, {}, 2);
  by_alone.set_reference(OwnGains(p));
  const double objective = by_alone.evaluate(Probe()).objective;
  std::vector<double> peak_constraint[2];
  for (int v = 0; v < 2; ++v) {
    const auto& plants = v == 0 ? constraint : stability;
    SCOPED_TRACE(v == 0 ? "constraint plants" : "stability plants");
    Evaluator ev(p.sim, p.eval, plants, {}, 2);
    ev.set_reference(OwnGains(p));
    const Evaluation ref = ev.evaluate_per_case(OwnGains(p));
    const Evaluation e = ev.evaluate(Probe(), true);
    ASSERT_EQ(e.diverged, 0);
    EXPECT_NEAR(e.objective, objective, 1e-12 * objective);
    const int np = static_cast<int>(plants.size());
    for (size_t first = 0; first < e.jobs.size(); first += np) {
      std::vector<double> largest(n, 0.0);
      for (int q = 0; q < np; ++q)
        for (int i = 0; i < n && plants[q].limited && !ref.jobs[first + q].diverged; ++i)
          largest[i] = std::max(largest[i], ref.jobs[first + q].peak_u(i));
      const auto& c = p.sim.cases[e.jobs[first].case_index];
      const auto mode = p.eval.objective.modes[e.jobs[first].mode_index];
      for (int i = 0; i < n; ++i) {
        double excess = -INFINITY;
        for (int q = 0; q < np; ++q) {
          if (!plants[q].limited) continue;
          const auto& r = ref.jobs[first + q];
          const double limit = f * (plants[q].included && !r.diverged ? r.peak_u(i) : largest[i]);
          excess = std::max(excess, e.jobs[first + q].peak_u(i) / limit - 1);
        }
        const std::string name = "peak_u:" + c.name + ":" +
                                 std::string(sltune::sim::to_string(mode)) + ":" +
                                 p.sim.coordinates()[i];
        const size_t k = std::find(e.constraint_names.begin(), e.constraint_names.end(), name) -
                         e.constraint_names.begin();
        ASSERT_LT(k, e.constraint_names.size()) << name;
        EXPECT_NEAR(e.constraints[k], excess, 1e-12) << name;
        peak_constraint[v].push_back(e.constraints[k]);
        if (v == 1 || i > 0 || first > 0) continue;
        const auto at = [&](const Design& x) { return ev.evaluate(x).constraints[k]; };
        ExpectGradientNear(e.constraint_gradients[k], CentralDifference(Probe(), at), 1e-4);
      }
    }
  }
  EXPECT_NE(peak_constraint[0], peak_constraint[1]);  // the constraint plants did count
}

// combine: dominance = max(worst (case, mode) cost - 1, largest peak / limit - 1), both over the
// plants where the reference converges: the reference itself scores 0 (cost exactly 1 there,
// peaks 1/f of their limits), another design the largest of those terms, recomputed here from
// its rollouts, and its Jet gradient is that of the active term (away from ties: at the
// reference every (case, mode) costs exactly 1, a kink of the max).
TEST(Evaluator, DominanceIsTheLargerOfCostExcessAndPeakExcess) {
  const auto& p = Tiny();
  sltune::eval::EvalSpec spec = p.eval;
  spec.objective.worst_case = spec.objective.dominance = true;
  Evaluator ev(p.sim, spec, Training(p), {}, 2);
  ev.set_reference(OwnGains(p));
  const double f = spec.constraints.peak_u_relative;
  ASSERT_GT(f, 1);
  const Evaluation ref = ev.evaluate_per_case(OwnGains(p));
  ASSERT_GT(ref.diverged, 0) << "the test needs plants where the reference diverges";
  EXPECT_NEAR(ref.objective, 0.0, 1e-12);
  const int nm = static_cast<int>(spec.objective.modes.size()),
            np = static_cast<int>(ev.plants().size());
  int cost_active = 0;
  Design slow = Probe();  // slow learning: a cost term, not a peak, is the largest
  slow.alpha1 = slow.alpha2 = slow.alpha_d = 0.05;
  slow.k1_0 = 0.5;
  for (const Design& d : {Probe(), slow}) {
    const Evaluation e = ev.evaluate(d, true);
    ASSERT_EQ(e.diverged, 0) << "a diverged rollout has no gradient to test";
    double worst_cost = -INFINITY, worst_peak = -INFINITY;
    for (int cm = 0; cm < static_cast<int>(p.sim.cases.size()) * nm; ++cm) {
      double sum = 0;
      int n = 0;
      for (int q = 0; q < np; ++q) {
        const int j = cm * np + q;
        if (ref.jobs[j].diverged) continue;
        sum += e.jobs[j].cost;
        ++n;
        for (int i = 0; i < p.sim.dof(); ++i)
          worst_peak = std::max(worst_peak, e.jobs[j].peak_u(i) / ev.peak_limit(j, i) - 1.0);
      }
      ASSERT_GT(n, 0);
      worst_cost = std::max(worst_cost, sum / n - 1.0);
    }
    EXPECT_NEAR(e.objective, std::max(worst_cost, worst_peak), 1e-12);
    for (const auto& name : e.constraint_names)  // the peaks are scored, not constrained
      EXPECT_NE(name.rfind("peak_u:", 0), 0u) << name;
    cost_active += worst_cost > worst_peak;
    const std::vector<double> fd =
        CentralDifference(d, [&](const Design& x) { return ev.evaluate(x).objective; });
    ExpectGradientNear(e.gradient, fd, 1e-4);
  }
  EXPECT_EQ(cost_active, 1) << "one design should be limited by a cost, the other by a peak";
}

TEST(Evaluator, RestrictedToOneCase) {
  const auto& p = Tiny();
  const Evaluator all(p.sim, p.eval, Training(p), {}, 1), hold(p.sim, p.eval, Training(p), {1}, 1);
  EXPECT_EQ(hold.cases(), std::vector<int>{1});
  const Evaluation a = all.evaluate(Probe()), h = hold.evaluate(Probe());
  ASSERT_EQ(h.case_mode_cost.size(), 2u);
  // The costs of case 1 are the same whether or not case 0 is scored too.
  EXPECT_TRUE(SameBits(h.case_mode_cost[0], a.case_mode_cost[2]));
  EXPECT_TRUE(SameBits(h.case_mode_cost[1], a.case_mode_cost[3]));
  for (const auto& j : h.jobs) EXPECT_EQ(j.case_index, 1);
}

// Each bad argument to a public function throws an ArgumentError whose message names what
// was expected.
void ExpectArgumentError(const std::function<void()>& call, const std::string& expected) {
  try {
    call();
    ADD_FAILURE() << "no ArgumentError; expected one naming \"" << expected << "\"";
  } catch (const sltune::ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(Evaluator, RefusesAConstructionWithoutPlantsScoredPlantsOrModes) {
  const auto& p = Tiny();
  ExpectArgumentError([&] { Evaluator(p.sim, p.eval, {}); }, "no plants, expected at least one");
  std::vector<sltune::eval::PlantSample> unscored = Training(p);
  for (auto& s : unscored) s.scored = false;
  ExpectArgumentError([&] { Evaluator(p.sim, p.eval, unscored); },
                      "plants is scored, expected at least one");
  sltune::eval::EvalSpec no_modes = p.eval;
  no_modes.objective.modes.clear();
  ExpectArgumentError([&] { Evaluator(p.sim, no_modes, Training(p)); },
                      "no modes in the objective, expected at least one");
  ExpectArgumentError(
      [&] {
        Evaluator(p.sim, p.eval, Training(p), {0, 7});
      },
      "case index 7 out of range, expected 0 to 1");
}

TEST(Evaluator, RefusesBadArgumentsToItsFunctions) {
  const auto& p = Tiny();
  Evaluator ev(p.sim, p.eval, Training(p), {}, 1);
  ExpectArgumentError([&] { ev.evaluate_per_case({Probe()}); },
                      "1 designs, expected one per problem case (2)");
  ExpectArgumentError([&] { ev.set_reference({}); },
                      "0 designs, expected one per problem case (2)");
  ExpectArgumentError([&] { ev.set_gradient_parameters({}); }, "0 parameters, expected 1 to 7");
  ExpectArgumentError([&] { ev.set_gradient_parameters(std::vector<int>(8, 0)); },
                      "8 parameters, expected 1 to 7");
  ExpectArgumentError(
      [&] {
        ev.set_gradient_parameters({0, 9});
      },
      "parameter index 9, expected 0 to 6");
  ExpectArgumentError(
      [&] { ev.scale_peak_limits({1.0}); },
      "1 factors, expected one per (case, mode, coordinate): " +
          std::to_string(p.sim.cases.size() * p.eval.objective.modes.size() * p.sim.dof()));
  const Evaluation before = ev.evaluate(Probe(), false, false);
  ExpectArgumentError([&] { ev.peak_ratios(before); }, "no reference yet, expected set_reference");
  ev.set_reference(OwnGains(p));
  ExpectArgumentError([&] { ev.peak_ratios(before); }, "expected one made after set_reference");
  EXPECT_EQ(ev.peak_ratios(ev.evaluate(Probe(), false, false)).size(),
            p.sim.cases.size() * p.eval.objective.modes.size() * p.sim.dof());
}

}  // namespace

namespace {

// Many blocks of the reduction: each (case, mode)'s 2500 plants are 313 blocks merged in a tree
// nine levels deep (the last block and subtrees partial), and the result must still be the
// aggregation over all of them.
TEST(Evaluator, BlockwiseReductionIsTheAggregationOverEveryPlant) {
  const auto& p = Tiny();
  sltune::eval::Uncertainty u = p.eval.uncertainty;
  u.validation = {{sltune::eval::Sampling::kUniform, 2500, 11, true}};
  std::vector<sltune::eval::PlantSample> plants = sltune::eval::validation_plants(p.sim, u);
  ASSERT_GT(plants.size(), 256u * Evaluator::kBlockPlants);
  for (size_t q = 0; q < plants.size(); q += 7) plants[q].scored = plants[q].limited = false;
  const int np = static_cast<int>(plants.size());
  using sltune::eval::AggKind;
  for (auto [kind, param] : {std::pair{AggKind::kMean, 0.0},
                             {AggKind::kWorst, 0.0},
                             {AggKind::kCvar, 0.9},
                             {AggKind::kMeanStd, 1.5}}) {
    SCOPED_TRACE(static_cast<int>(kind));
    sltune::eval::EvalSpec spec = p.eval;
    spec.objective.aggregation = {kind, param};
    spec.constraints.no_divergence = true;
    const Evaluator ev(p.sim, spec, plants, {}, 2);
    Design bad = Probe();
    bad.alpha_d = 18;  // fast gain learning: some sampled runs diverge
    const Evaluation e = ev.evaluate(bad);
    ASSERT_EQ(static_cast<int>(e.jobs.size()), ev.jobs());
    double divergence = 0;
    int diverged = 0;
    for (size_t first = 0, g = 0; first < e.jobs.size(); first += np, ++g) {
      std::vector<double> costs;
      for (int q = 0; q < np; ++q) {
        const auto& j = e.jobs[first + q];
        if (plants[q].scored) costs.push_back(j.cost);
        if (j.diverged) divergence += 2.0 - j.t_fail / p.sim.settings.horizon(), ++diverged;
      }
      const double flat = sltune::eval::aggregate(spec.objective.aggregation, costs);
      EXPECT_NEAR(e.case_mode_cost[g], flat, 1e-12 * std::abs(flat));
    }
    EXPECT_EQ(e.diverged, diverged);
    EXPECT_GT(diverged, 0);
    const auto& names = e.constraint_names;
    const size_t k = std::find(names.begin(), names.end(), "no_divergence") - names.begin();
    ASSERT_LT(k, names.size());
    EXPECT_NEAR(e.constraints[k], divergence - 0.5, 1e-9 * divergence);
  }
}

}  // namespace

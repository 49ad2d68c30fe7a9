#include "sltune/sim/rollout.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../alloc_count.hpp"
#include "../test_util.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/sim/problem.hpp"

namespace {

using namespace sltune;
using test::ppr_table1;
using test::ppr_table2;

sim::Scenario ppr_scenario(double x_amp = 1.0) {
  sim::Scenario s;
  s.name = "test";
  s.reference.resize(3);
  s.reference[0].terms = {{x_amp, 1.0, M_PI / 2}};  // cos t
  s.reference[1].terms = {{1.0, 0.25, 0.0}};        // sin(t/4)
  s.reference[2].terms = {{M_PI / 4, 0.5, M_PI / 2}};
  s.disturbance.constant = {0, 0, 0};
  s.q0 = s.qd0 = s.dhat0 = {0, 0, 0};
  return s;
}

sim::SimSettings settings(double step, double horizon, sim::Mode mode) {
  sim::SimSettings set;
  set.step = step;
  set.steps = static_cast<int>(std::round(horizon / step));
  set.mode = mode;
  return set;
}

// Exact nominal model, no disturbance, no adaptation: the error obeys e'' + k2 e' + k1 e = 0
// (eqs. 9-10), here underdamped (k1 = 4, k2 = 2: zeta wn = 1, wd = sqrt 3).
TEST(Rollout, ErrorFollowsClosedFormLinearDynamicsWithExactModel) {
  const auto plant = ppr_table1();
  const sim::Scenario sc = ppr_scenario();
  control::Design<double> d;
  d.k1_0 = 4;
  d.k2_0 = 2;
  d.alpha1 = d.alpha2 = d.alpha_d = 0;
  const auto set = settings(0.05, 10, sim::Mode::kContinuous);
  sim::Trace trace(3, set.steps + 1);
  const auto res = sim::rollout(plant, plant, sc, set, d, &trace);
  ASSERT_FALSE(res.diverged);
  ASSERT_EQ(trace.used, set.steps + 1);
  const double wd = std::sqrt(3.0);
  double worst = 0;
  for (int k = 0; k < trace.used; ++k) {
    const double t = trace.rows(k, 0);
    for (int i = 0; i < 3; ++i) {
      double r0, rd0, rdd0;
      sc.reference[i].eval(0, r0, rd0, rdd0);
      const double e0 = r0 - sc.q0[i], ed0 = rd0 - sc.qd0[i];
      const double closed = std::exp(-t) * (e0 * std::cos(wd * t) + (ed0 + e0) / wd * std::sin(wd * t));
      const double e = trace.rows(k, 1 + 6 + i) - trace.rows(k, 1 + i);  // ref - q
      worst = std::max(worst, std::abs(e - closed));
    }
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(worst, 0.0);  // RK4 is not exact on the nonlinear plant state
}

// Case II: at the steady state q = q_d, q' = 0, c = 0 the plant gives M^-1 u + d = 0 and the law
// gives u = -M^ d_hat, so d_hat -> M^(q_d)^-1 M(q_d) d. M is written out here from eq. (24).
TEST(Rollout, CaseTwoDisturbanceEstimateConvergesToLumpedDisturbance) {
  auto mass = [](double m1, double m2, double m3, double J3, double l, double th) {
    Eigen::Matrix3d M;
    M << m1 + m2 + m3, 0, -m3 * l * std::sin(th), 0, m2 + m3, m3 * l * std::cos(th),
        -m3 * l * std::sin(th), m3 * l * std::cos(th), J3 + m3 * l * l;
    return M;
  };
  const double th = M_PI / 2;
  const Eigen::Vector3d d(0.5, 0.5, 0.5);
  const Eigen::Vector3d lumped =
      mass(4, 8, 12, 1.7, 0.8, th).lu().solve(mass(5, 10, 15, 1.5, 0.5, th) * d);
  const sim::Problem p = io::load_problem(test::source_path("problems/ppr_paper.yaml"));
  const sim::Scenario& sc = p.cases[p.find_case("case_II")];
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    const auto r = sim::simulate(p, sc, sc.design, mode);
    ASSERT_FALSE(r.diverged) << sim::to_string(mode);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.final_dhat(i), lumped(i), 1e-4) << sim::to_string(mode);
  }
}

TEST(Rollout, PaperConstantCasesTrackWithinOneMillimetre) {
  const sim::Problem p = io::load_problem(test::source_path("problems/ppr_paper.yaml"));
  for (const char* name : {"case_II", "case_III"})
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      const sim::Scenario& sc = p.cases[p.find_case(name)];
      const auto r = sim::simulate(p, sc, sc.design, mode);
      ASSERT_FALSE(r.diverged);
      EXPECT_LT(r.final_error.cwiseAbs().maxCoeff(), 1e-3) << name << " " << sim::to_string(mode);
    }
}

// An unstable design (k2 < 0, no adaptation: e'' - e' + 4e = 0 grows like e^{t/2}) must end as
// diverged data: finite statistics, a failure time inside the horizon, no exception.
TEST(Rollout, DivergenceIsReportedAsData) {
  const auto plant = ppr_table1();
  control::Design<double> d;
  d.k1_0 = 4;
  d.k2_0 = -1;
  d.alpha1 = d.alpha2 = d.alpha_d = 0;
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    auto set = settings(0.05, 70, mode);
    set.max_abs_state = 100;
    sim::Trace trace(3, set.steps + 1);
    const auto r = sim::rollout(plant, ppr_table2(), ppr_scenario(), set, d, &trace);
    EXPECT_TRUE(r.diverged);
    EXPECT_GT(r.t_fail, 0);
    EXPECT_LT(r.t_fail, 70);
    EXPECT_EQ(r.samples, trace.used);
    EXPECT_NEAR(r.t_fail, r.samples * set.step, 1e-9);
    EXPECT_TRUE(r.whole.ise.allFinite());
    EXPECT_TRUE(r.peak_u.allFinite());
    EXPECT_TRUE(std::isfinite(r.margin_min));
    EXPECT_LE(trace.rows.topRows(trace.used).cwiseAbs().maxCoeff(), 1e300);
  }
}

// Learning rates far beyond stability blow up to inf/NaN within a few samples: still data.
TEST(Rollout, NonFiniteBlowUpIsReportedAsData) {
  control::Design<double> d;
  d.alpha1 = d.alpha2 = d.alpha_d = 1e8;
  auto set = settings(0.05, 70, sim::Mode::kSampled);
  set.max_abs_state = 1e300;
  const auto r = sim::rollout(ppr_table1(), ppr_table2(), ppr_scenario(), set, d);
  EXPECT_TRUE(r.diverged);
  EXPECT_TRUE(r.whole.ise.allFinite());
  EXPECT_TRUE(r.whole.max_abs.allFinite());
}

// The sampled-data implementation approaches the continuous one as the sample time shrinks
// (zero-order hold and backward differences are first order in h).
TEST(Rollout, SampledConvergesToContinuousAsStepShrinks) {
  const sim::Problem p = io::load_problem(test::source_path("problems/ppr_paper.yaml"));
  sim::Scenario sc = p.cases[p.find_case("case_II")];
  auto gap = [&](double h) {
    double worst = 0;
    sim::Trace tc(3, 0), ts(3, 0);
    for (auto [mode, tr] : {std::pair{sim::Mode::kContinuous, &tc}, {sim::Mode::kSampled, &ts}}) {
      auto set = settings(h, 10, mode);
      *tr = sim::Trace(3, set.steps + 1);
      sim::rollout(ppr_table1(), ppr_table2(), sc, set, sc.design, tr);
    }
    for (int k = 0; k < tc.used; ++k)
      for (int i = 1; i <= 3; ++i) worst = std::max(worst, std::abs(tc.rows(k, i) - ts.rows(k, i)));
    return worst;
  };
  const double g1 = gap(0.05), g2 = gap(0.0125);
  EXPECT_GT(g1, 0);
  EXPECT_LT(g2, g1 / 2.5) << g1 << " " << g2;
}

TEST(Rollout, TimeLoopDoesNotAllocate) {
  const sim::Scenario sc = ppr_scenario();
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    const auto set = settings(0.05, 70, mode);
    sim::Trace trace(3, set.steps + 1);
    control::Design<double> d;
    sim::RolloutResult<double> r;
    const long allocations = test::allocations_during(
        [&] { r = sim::rollout(ppr_table1(), ppr_table2(), sc, set, d, &trace); });
    if (allocations < 0) GTEST_SKIP() << "allocations cannot be counted in this build";
    EXPECT_EQ(allocations, 0);
    EXPECT_EQ(r.samples, set.steps + 1);
  }
}

TEST(Rollout, Condition21MarginIsRecordedAlongTheRun) {
  const sim::Problem p = io::load_problem(test::source_path("problems/ppr_paper.yaml"));
  const sim::Scenario& sc = p.cases[0];
  sim::Trace trace(3, 0);
  const auto r = sim::simulate(p, sc, sc.design, sim::Mode::kContinuous, &trace);
  const auto& d = sc.design;
  EXPECT_EQ(r.margin0, control::condition21_margin(d, d.k1_0, d.k2_0));
  double lowest = INFINITY;
  for (int k = 0; k < trace.used; ++k)
    lowest = std::min(lowest, control::condition21_margin(d, trace.rows(k, 13), trace.rows(k, 14)));
  EXPECT_DOUBLE_EQ(r.margin_min, lowest);
}

}  // namespace

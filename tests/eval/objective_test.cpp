// Cost of a rollout, the divergence penalty, the case scale and the aggregations over plants,
// each against the formula written out here (values and, through ceres::Jet, derivatives).
#include "sltune/eval/objective.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>
#include <vector>

#include "sltune/sim/problem.hpp"
#include "../test_util.hpp"

namespace {

using sltune::eval::AggKind;
using sltune::eval::Aggregation;
using sltune::eval::aggregate;
using sltune::eval::AggregationPart;
using Jet = ceres::Jet<double, 7>;

const std::vector<double> kValues{0.7, 3.25, 0.1, 2.0, 5.5, 1.3, 0.45, 2.0, 4.1, 0.9};

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double PopStd(const std::vector<double>& v) {
  const double mu = Mean(v);
  double s = 0;
  for (double x : v) s += (x - mu) * (x - mu);
  return std::sqrt(s / static_cast<double>(v.size()));
}

// CVaR at beta = percent / 100: the mean of the ceil((1 - beta) n) largest values, the count
// computed in integers.
double Cvar(std::vector<double> v, int percent) {
  const int n = static_cast<int>(v.size());
  const int m = std::max(1, ((100 - percent) * n + 99) / 100);
  std::sort(v.begin(), v.end(), std::greater<>());
  return std::accumulate(v.begin(), v.begin() + m, 0.0) / m;
}

TEST(Aggregate, MeanAndWorst) {
  EXPECT_NEAR(aggregate(Aggregation{AggKind::kMean, 0}, kValues), Mean(kValues), 1e-14);
  EXPECT_EQ(aggregate(Aggregation{AggKind::kWorst, 0}, kValues), 5.5);
  EXPECT_EQ(aggregate(Aggregation{AggKind::kMean, 0}, std::vector<double>{4.0}), 4.0);
  EXPECT_EQ(aggregate(Aggregation{AggKind::kWorst, 0}, std::vector<double>{-1.0, -3.0}), -1.0);
}

TEST(Aggregate, CvarIsTheMeanOfTheWorstFraction) {
  for (int n : {1, 3, 7, 10}) {
    const std::vector<double> v(kValues.begin(), kValues.begin() + n);
    // Includes betas where (1 - beta) n is a whole number in exact arithmetic but not in
    // floating point (0.7 * 10, 0.3 * 10, ...).
    for (int percent : {0, 10, 25, 30, 50, 70, 75, 90, 95, 99}) {
      SCOPED_TRACE("n " + std::to_string(n) + " beta " + std::to_string(percent) + "%");
      const Aggregation a{AggKind::kCvar, percent / 100.0};
      EXPECT_NEAR(aggregate(a, v), Cvar(v, percent), 1e-14);
    }
  }
}

TEST(Aggregate, CvarLimitsAreMeanAndWorst) {
  EXPECT_NEAR(aggregate(Aggregation{AggKind::kCvar, 0.0}, kValues), Mean(kValues), 1e-14);
  EXPECT_EQ(aggregate(Aggregation{AggKind::kCvar, 0.999}, kValues), 5.5);
  EXPECT_EQ(aggregate(Aggregation{AggKind::kCvar, 1 - 1e-12}, kValues), 5.5);
}

TEST(Aggregate, MeanStdUsesThePopulationStd) {
  for (double kappa : {0.0, 0.5, 1.0, 3.0}) {
    const Aggregation a{AggKind::kMeanStd, kappa};
    EXPECT_NEAR(aggregate(a, kValues), Mean(kValues) + kappa * PopStd(kValues), 1e-13) << kappa;
  }
  // Equal values: no spread.
  EXPECT_EQ(aggregate(Aggregation{AggKind::kMeanStd, 2.0}, std::vector<double>(5, 1.5)), 1.5);
  // Two values a, b: std = |a - b| / 2.
  EXPECT_NEAR(aggregate(Aggregation{AggKind::kMeanStd, 1.0}, std::vector<double>{1.0, 3.0}), 3.0,
              1e-15);
}

TEST(Aggregate, DoesNotDependOnTheOrder) {
  const std::vector<Aggregation> all{{AggKind::kMean, 0},    {AggKind::kWorst, 0},
                                     {AggKind::kCvar, 0.3},  {AggKind::kCvar, 0.75},
                                     {AggKind::kMeanStd, 1}, {AggKind::kMeanStd, 0.25}};
  for (const Aggregation& a : all) {
    const double ref = aggregate(a, kValues);
    std::vector<double> p = kValues;
    std::reverse(p.begin(), p.end());
    EXPECT_NEAR(aggregate(a, p), ref, 1e-14 * std::abs(ref)) << a.text();
    std::rotate(p.begin(), p.begin() + 3, p.end());
    EXPECT_NEAR(aggregate(a, p), ref, 1e-14 * std::abs(ref)) << a.text();
    std::sort(p.begin(), p.end());
    EXPECT_NEAR(aggregate(a, p), ref, 1e-14 * std::abs(ref)) << a.text();
  }
}

// The parts of consecutive blocks, merged in any grouping, give the whole set's aggregation: the
// worst value and the cvar tail exactly (merge is associative there: a later value replaces an
// earlier one only when strictly larger, tail ties stay in order), the sums to rounding.
TEST(Aggregate, MergedBlocksAreTheWholeSet) {
  std::vector<double> v = kValues;
  v.insert(v.end(), kValues.begin(), kValues.end());  // every value twice: ties across blocks
  const std::vector<Aggregation> all{{AggKind::kMean, 0}, {AggKind::kWorst, 0},
                                     {AggKind::kCvar, 0.6}, {AggKind::kMeanStd, 1.5}};
  for (const Aggregation& a : all) {
    std::vector<AggregationPart<double>> parts;
    for (size_t b = 0; b < v.size(); b += 3) {
      parts.emplace_back();
      for (size_t i = b; i < std::min(v.size(), b + 3); ++i)
        sltune::eval::add_value(a, parts.back(), v[i]);
      sltune::eval::close_block(a, parts.back(), v.size());
    }
    auto merged = [&](bool from_left) {
      std::vector<AggregationPart<double>> p = parts;
      if (from_left) {
        for (size_t k = 1; k < p.size(); ++k) sltune::eval::merge(a, p[0], p[k], v.size());
        return p[0];
      }
      for (size_t k = p.size() - 1; k > 0; --k) sltune::eval::merge(a, p[k - 1], p[k], v.size());
      return p[0];
    };
    AggregationPart<double> left = merged(true), right = merged(false);
    if (a.kind == AggKind::kMeanStd) {  // the second round, once the mean is known
      const double mu = left.sum / static_cast<double>(v.size());
      for (double x : v) sltune::eval::add_spread(left, x, mu), sltune::eval::add_spread(right, x, mu);
    }
    const double whole = aggregate(a, v);
    const double l = sltune::eval::fold<double>(a, std::span(&left, 1), v.size());
    const double r = sltune::eval::fold<double>(a, std::span(&right, 1), v.size());
    EXPECT_NEAR(l, whole, 1e-14 * std::abs(whole)) << a.text();
    EXPECT_NEAR(r, whole, 1e-14 * std::abs(whole)) << a.text();
    if (a.kind == AggKind::kWorst || a.kind == AggKind::kCvar) {
      EXPECT_EQ(l, whole) << a.text();
      EXPECT_EQ(left.tail, right.tail) << a.text();
    }
  }
}

TEST(Aggregate, SameInputsGiveTheSameBits) {
  const Aggregation a{AggKind::kCvar, 0.5};
  const double x = aggregate(a, kValues), y = aggregate(a, std::vector<double>(kValues));
  EXPECT_EQ(std::memcmp(&x, &y, sizeof x), 0);
}

TEST(Aggregation, Text) {
  EXPECT_EQ((Aggregation{AggKind::kMean, 0}).text(), "mean");
  EXPECT_EQ((Aggregation{AggKind::kWorst, 0}).text(), "worst");
  EXPECT_EQ((Aggregation{AggKind::kCvar, 0.9}).text(), "cvar:0.9");
  EXPECT_EQ((Aggregation{AggKind::kMeanStd, 2}).text(), "mean_std:2");
  EXPECT_TRUE((Aggregation{AggKind::kMean, 0}).is_sum_of_squares());
  EXPECT_FALSE((Aggregation{AggKind::kCvar, 0.5}).is_sum_of_squares());
}

// Jets x_i = a_i + sum_k b_ik eps_k with arbitrary b: the derivative of the aggregate is the
// derivative of its formula.
std::vector<Jet> Jets(const std::vector<double>& a) {
  std::vector<Jet> out;
  for (size_t i = 0; i < a.size(); ++i) {
    Jet j(a[i]);
    for (int k = 0; k < 7; ++k) j.v[k] = std::sin(1.0 + 3.0 * static_cast<double>(i) + k) * (k + 1);
    out.push_back(j);
  }
  return out;
}

void ExpectJetNear(const Jet& got, double value, const Eigen::Matrix<double, 7, 1>& deriv,
                   double tol) {
  EXPECT_NEAR(got.a, value, tol);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(got.v[k], deriv[k], tol) << "derivative " << k;
}

TEST(Aggregate, JetDerivativesFollowTheFormula) {
  const std::vector<Jet> x = Jets(kValues);
  const double n = static_cast<double>(x.size());
  Eigen::Matrix<double, 7, 1> dmean = Eigen::Matrix<double, 7, 1>::Zero();
  for (const Jet& j : x) dmean += j.v / n;

  {
    SCOPED_TRACE("mean");
    ExpectJetNear(aggregate(Aggregation{AggKind::kMean, 0}, x), Mean(kValues), dmean, 1e-13);
  }
  {
    SCOPED_TRACE("worst");
    const size_t worst = std::max_element(kValues.begin(), kValues.end()) - kValues.begin();
    ExpectJetNear(aggregate(Aggregation{AggKind::kWorst, 0}, x), kValues[worst], x[worst].v, 0);
  }
  {
    SCOPED_TRACE("cvar:0.75");  // the mean of the ceil(2.5) = 3 largest of 10
    std::vector<size_t> idx(x.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](size_t i, size_t j) { return kValues[i] > kValues[j]; });
    ASSERT_NE(kValues[idx[2]], kValues[idx[3]]);  // no tie at the cut
    Eigen::Matrix<double, 7, 1> d = Eigen::Matrix<double, 7, 1>::Zero();
    for (int r = 0; r < 3; ++r) d += x[idx[r]].v / 3.0;
    ExpectJetNear(aggregate(Aggregation{AggKind::kCvar, 0.75}, x), Cvar(kValues, 75), d, 1e-13);
  }
  {
    SCOPED_TRACE("mean_std:1.5");
    // d(mu + kappa sigma) = dmu + kappa / (n sigma) sum (x_i - mu)(dx_i - dmu).
    const double mu = Mean(kValues), sigma = PopStd(kValues), kappa = 1.5;
    Eigen::Matrix<double, 7, 1> dsigma = Eigen::Matrix<double, 7, 1>::Zero();
    for (size_t i = 0; i < x.size(); ++i) dsigma += (kValues[i] - mu) * (x[i].v - dmean);
    dsigma /= n * sigma;
    ExpectJetNear(aggregate(Aggregation{AggKind::kMeanStd, kappa}, x), mu + kappa * sigma,
                  dmean + kappa * dsigma, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Cost of one rollout.

sltune::eval::Objective TwoCoordObjective() {
  sltune::eval::Objective o;
  o.error_weight = {1.0, 2.0};
  o.effort_weight = {0.1, 0.0};
  o.divergence_penalty = 10;
  return o;
}

sltune::sim::RolloutResult<double> Converged(double ise0, double ise1, double eff0, double eff1) {
  sltune::sim::RolloutResult<double> r;
  r.whole.ise = sltune::VecX<double>(2);
  r.whole.ise << ise0, ise1;
  r.effort = sltune::VecX<double>(2);
  r.effort << eff0, eff1;
  return r;
}

sltune::sim::RolloutResult<double> Diverged(double t_fail) {
  sltune::sim::RolloutResult<double> r = Converged(1e6, 1e6, 1e6, 1e6);  // stats before failure
  r.diverged = true;
  r.t_fail = t_fail;
  return r;
}

TEST(RolloutCost, ConvergedIsWeightedIsePlusEffortOverScale) {
  const auto o = TwoCoordObjective();
  const auto r = Converged(0.5, 0.25, 3.0, 7.0);
  EXPECT_NEAR(sltune::eval::rollout_cost(r, o, 2.0, 10.0), (1.0 * 0.5 + 2.0 * 0.25 + 0.1 * 3.0) / 2.0,
              1e-15);
}

TEST(RolloutCost, DivergedCostsPenaltyTimesTwoMinusFailureFraction) {
  const auto o = TwoCoordObjective();
  const double T = 6.0;
  for (double t : {0.05, 1.0, 3.0, 5.95, 6.0}) {
    const double c = sltune::eval::rollout_cost(Diverged(t), o, 2.0, T);
    EXPECT_NEAR(c, 10.0 * (2.0 - t / T), 1e-13) << t;
    EXPECT_TRUE(std::isfinite(c));
  }
  // Earlier failures cost more.
  double last = INFINITY;
  for (double t = 0.05; t <= T; t += 0.05) {
    const double c = sltune::eval::rollout_cost(Diverged(t), o, 2.0, T);
    EXPECT_LT(c, last) << t;
    last = c;
  }
}

TEST(RolloutCost, DivergedCostsMoreThanAnyConvergedRunBelowThePenalty) {
  const auto o = TwoCoordObjective();
  const double T = 6.0, scale = 0.3;
  const double latest_failure = sltune::eval::rollout_cost(Diverged(T), o, scale, T);
  for (double target : {0.0, 1.0, 9.0, 9.999}) {
    // ISE on coordinate 0 only, so the normalised cost is `target`.
    const auto r = Converged(target * scale, 0.0, 0.0, 0.0);
    const double c = sltune::eval::rollout_cost(r, o, scale, T);
    ASSERT_NEAR(c, target, 1e-12);
    EXPECT_GT(latest_failure, c);
    EXPECT_GT(sltune::eval::rollout_cost(Diverged(0.5 * T), o, scale, T), c);
  }
}

// A converged run whose normalised cost would exceed the penalty is capped at it, so no diverged
// run is ever cheaper than a converged one.
TEST(RolloutCost, ConvergedCostIsCappedBelowEveryDivergedCost) {
  const auto o = TwoCoordObjective();
  const double T = 6.0, scale = 0.3;
  for (double target : {10.0, 50.0, 1e6}) {
    const double c = sltune::eval::rollout_cost(Converged(target * scale, 0.0, 0.0, 0.0), o, scale, T);
    EXPECT_EQ(c, o.divergence_penalty);
    EXPECT_GT(sltune::eval::rollout_cost(Diverged(0.999 * T), o, scale, T), c);
  }
}

TEST(RolloutCost, JetCostCarriesTheDerivativeOfConvergedRuns) {
  const auto o = TwoCoordObjective();
  sltune::sim::RolloutResult<Jet> r;
  r.whole.ise = sltune::VecX<Jet>(2);
  r.effort = sltune::VecX<Jet>(2);
  r.whole.ise(0) = Jet(0.5, 0);
  r.whole.ise(1) = Jet(0.25, 1);
  r.effort(0) = Jet(3.0, 2);
  r.effort(1) = Jet(7.0, 3);
  const Jet c = sltune::eval::rollout_cost(r, o, 2.0, 6.0);
  EXPECT_NEAR(c.a, (0.5 + 0.5 + 0.3) / 2.0, 1e-15);
  EXPECT_NEAR(c.v[0], 1.0 / 2.0, 1e-15);
  EXPECT_NEAR(c.v[1], 2.0 / 2.0, 1e-15);
  EXPECT_NEAR(c.v[2], 0.1 / 2.0, 1e-15);
  EXPECT_EQ(c.v[3], 0.0);
  // A diverged run's penalty does not depend on the design.
  r.diverged = true;
  r.t_fail = 3.0;
  const Jet p = sltune::eval::rollout_cost(r, o, 2.0, 6.0);
  EXPECT_NEAR(p.a, 15.0, 1e-13);
  EXPECT_TRUE(p.v.isZero());
}

// ---------------------------------------------------------------------------------------------
// Case scale.

TEST(CaseScale, ConstantReferenceFromRestIsWeightedSquareTimesHorizon) {
  sltune::sim::Problem p;
  p.truth = sltune::test::ppr_table1();
  p.nominal = sltune::test::ppr_table2();
  p.settings.step = 0.05;
  p.settings.steps = 120;
  sltune::sim::Scenario s;
  const std::vector<double> r{1.0, 2.0, M_PI / 2};
  for (double x : r) s.reference.push_back({x, {}, {}});
  s.q0 = {0, 0, 0};
  const std::vector<double> w{1.0, 0.5, 3.0};
  const double T = p.settings.horizon();
  double want = 0;
  for (int i = 0; i < 3; ++i) want += w[i] * r[i] * r[i] * T;
  EXPECT_NEAR(sltune::eval::case_scale(p, s, w), want, 1e-12 * want);

  // From q0 = r on one coordinate, that coordinate adds nothing.
  s.q0 = {1.0, 0, 0};
  EXPECT_NEAR(sltune::eval::case_scale(p, s, w), want - w[0] * T, 1e-12 * want);
}

TEST(CaseScale, SinusoidIsIntegratedByTheTrapezoidRule) {
  // r = sin(t) over whole periods on a fine grid: integral of sin^2 = T / 2.
  sltune::sim::Problem p;
  p.truth = sltune::test::ppr_table1();
  p.nominal = sltune::test::ppr_table2();
  p.settings.step = 2 * M_PI / 1000;
  p.settings.steps = 2000;
  sltune::sim::Scenario s;
  s.reference = {{0, {{1.0, 1.0, 0.0}}, {}}, {0, {}, {}}, {0, {}, {}}};
  s.q0 = {0, 0, 0};
  EXPECT_NEAR(sltune::eval::case_scale(p, s, {2.0, 1.0, 1.0}), 2.0 * 2 * M_PI, 1e-9);
}

}  // namespace

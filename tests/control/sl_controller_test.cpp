#include "sltune/control/sl_controller.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "../test_util.hpp"
#include "sltune/model/plant.hpp"

namespace {

using namespace sltune;

// Condition (21) against the roots of the characteristic polynomial (20), computed as the
// eigenvalues of its companion matrix: margin > 0 exactly when every root is in the open LHP.
TEST(SlController, Condition21MatchesRouthHurwitzOfEq20) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> logu(-2, 2);
  int stable = 0, unstable = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    control::Design<double> d;
    d.k1d = std::pow(10, logu(rng));
    d.k2d = std::pow(10, logu(rng));
    d.alpha_d = std::pow(10, logu(rng));
    const double k1 = std::pow(10, logu(rng)), k2 = std::pow(10, logu(rng));
    const double a2 = k2 + d.alpha_d, a1 = k1 + d.alpha_d * d.k2d, a0 = d.k1d * d.alpha_d;
    Eigen::Matrix3d C;
    C << -a2, -a1, -a0, 1, 0, 0, 0, 1, 0;
    const double max_re = C.eigenvalues().real().maxCoeff();
    const double margin = control::condition21_margin(d, k1, k2);
    if (std::abs(max_re) < 1e-9) continue;  // on the boundary: numerically undecidable
    EXPECT_EQ(margin > 0, max_re < 0) << "margin " << margin << " max Re " << max_re;
    (margin > 0 ? stable : unstable)++;
  }
  EXPECT_GT(stable, 100);
  EXPECT_GT(unstable, 100);
}

// Eqs. (13)-(14) are gradient descent on C = 1/2 |c|^2 with e2' = -k1 e1 - k2 e2 - d + d_hat
// (eq. 10): check each rate against a finite-difference gradient of C.
TEST(SlController, UpdateRulesAreGradientDescentOnEq12) {
  control::Design<double> d;
  d.k1d = 1.3;
  d.k2d = 2.1;
  d.alpha1 = 0.7;
  d.alpha2 = 0.4;
  d.alpha_d = 1.9;
  const Vec<double, 3> e1(0.3, -0.2, 0.5), e2(-0.1, 0.4, 0.2), dist(0.5, -0.3, 0.2);
  auto cost = [&](double k1, double k2, const Vec<double, 3>& dhat) {
    const Vec<double, 3> e2dot = -k1 * e1 - k2 * e2 - dist + dhat;
    const Vec<double, 3> c = e2dot + d.k2d * e2 + d.k1d * e1;
    return 0.5 * c.squaredNorm();
  };
  const double k1 = 1.1, k2 = 0.9;
  const Vec<double, 3> dhat(0.1, 0.2, -0.1);
  const Vec<double, 3> e2dot = -k1 * e1 - k2 * e2 - dist + dhat;
  const auto rates = control::learning_rates<double, 3>(d, e1, e2, e2dot);
  const double h = 1e-6;
  EXPECT_NEAR(rates.k1dot, -d.alpha1 * (cost(k1 + h, k2, dhat) - cost(k1 - h, k2, dhat)) / (2 * h),
              1e-8);
  EXPECT_NEAR(rates.k2dot, -d.alpha2 * (cost(k1, k2 + h, dhat) - cost(k1, k2 - h, dhat)) / (2 * h),
              1e-8);
  for (int i = 0; i < 3; ++i) {
    Vec<double, 3> dp = dhat, dm = dhat;
    dp(i) += h;
    dm(i) -= h;
    EXPECT_NEAR(rates.dhatdot(i), -d.alpha_d * (cost(k1, k2, dp) - cost(k1, k2, dm)) / (2 * h),
                1e-8);
  }
}

// With the nominal model equal to the plant, law (8) linearises exactly:
// q'' = k1 e1 + k2 e2 + r'' - d_hat + d (eq. 10).
template <class Plant>
void expect_exact_linearisation(const Plant& plant) {
  constexpr int N = Plant::kDof;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-2, 2);
  for (int trial = 0; trial < 100; ++trial) {
    Vec<double, N> q, qd, e1, e2, rdd, dhat, dist;
    for (int i = 0; i < N; ++i) {
      q(i) = U(rng), qd(i) = U(rng), e1(i) = U(rng), e2(i) = U(rng);
      rdd(i) = U(rng), dhat(i) = U(rng), dist(i) = U(rng);
    }
    const double k1 = 1.7, k2 = 0.6;
    const auto u = control::sl_control(plant, q, qd, e1, e2, rdd, k1, k2, dhat);
    const Vec<double, N> qdd = model::acceleration(plant, q, qd, u, dist);
    const Vec<double, N> expected = k1 * e1 + k2 * e2 + rdd - dhat + dist;
    EXPECT_LT((qdd - expected).norm(), 1e-10 * (1 + expected.norm()));
  }
}

TEST(SlController, LawLinearisesExactlyWithExactModel) {
  expect_exact_linearisation(test::ppr_table1());
  expect_exact_linearisation(test::arm_example());
}

TEST(SlController, DesignIndexingFollowsNames) {
  control::Design<double> d;
  for (int i = 0; i < control::Design<double>::kSize; ++i) d[i] = i + 1;
  EXPECT_EQ(d.k1d, 1);
  EXPECT_EQ(d.alpha_d, 5);
  EXPECT_EQ(d.k2_0, 7);
  EXPECT_EQ(control::Design<double>::kNames[4], "alpha_d");
}

}  // namespace

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <cstdlib>
#include <random>

#include "../test_util.hpp"
#include "sltune/model/plant.hpp"
#include "sltune/sim/rk4.hpp"

namespace {

using namespace sltune;
using test::arm_example;
using test::ppr_table1;
using test::ppr_table2;

template <class Plant>
void expect_mass_matrix_spd(const Plant& plant) {
  constexpr int N = Plant::kDof;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-10, 10);
  for (int trial = 0; trial < 200; ++trial) {
    Vec<double, N> q, qd;
    for (int i = 0; i < N; ++i) q(i) = U(rng), qd(i) = U(rng);
    Mat<double, N> M;
    Vec<double, N> F;
    plant.dynamics(q, qd, M, F);
    EXPECT_LT((M - M.transpose()).norm(), 1e-14 * M.norm());
    Eigen::SelfAdjointEigenSolver<Mat<double, N>> eig(M);
    EXPECT_GT(eig.eigenvalues()(0), 0.0);
  }
}

TEST(Plant, PprMassMatrixSymmetricPositiveDefinite) {
  expect_mass_matrix_spd(ppr_table1());
  expect_mass_matrix_spd(ppr_table2());
}

TEST(Plant, ArmMassMatrixSymmetricPositiveDefinite) { expect_mass_matrix_spd(arm_example()); }

TEST(Plant, PprMassMatrixMatchesLagrangianEq22) {
  // T = 1/2 (m1+m2) x'^2 + 1/2 m2 y'^2 + 1/2 m3 |v3|^2 + 1/2 J3 theta'^2 with v3 from eq. (23).
  const auto plant = ppr_table1();
  const double m1 = 5, m2 = 10, m3 = 15, J3 = 1.5, l = 0.5;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-3, 3);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec<double, 3> q(U(rng), U(rng), U(rng)), qd(U(rng), U(rng), U(rng));
    const double vx = qd(0) - l * qd(2) * std::sin(q(2)), vy = qd(1) + l * qd(2) * std::cos(q(2));
    const double T = 0.5 * (m1 + m2) * qd(0) * qd(0) + 0.5 * m2 * qd(1) * qd(1) +
                     0.5 * m3 * (vx * vx + vy * vy) + 0.5 * J3 * qd(2) * qd(2);
    EXPECT_NEAR(model::kinetic_energy(plant, q, qd), T, 1e-12 * T);
  }
}

/// Free motion (u = 0, d = 0) of a plant: returns the relative drift of total energy over
/// `horizon` with RK4 step h.
template <class Plant>
double energy_drift(const Plant& plant, const Vec<double, 2 * Plant::kDof>& x0, double h,
                    double horizon) {
  constexpr int N = Plant::kDof;
  using X = Vec<double, 2 * N>;
  auto f = [&](double, const X& x) {
    X dx;
    dx << x.template tail<N>(),
        model::acceleration(plant, Vec<double, N>(x.template head<N>()),
                            Vec<double, N>(x.template tail<N>()), Vec<double, N>::Zero().eval(),
                            Vec<double, N>::Zero().eval());
    return dx;
  };
  auto energy = [&](const X& x) {
    const Vec<double, N> q = x.template head<N>(), qd = x.template tail<N>();
    return model::kinetic_energy(plant, q, qd) + plant.potential(q);
  };
  X x = x0;
  const double e0 = energy(x);
  const int steps = static_cast<int>(std::round(horizon / h));
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    x = sim::rk4_step(f, k * h, x, h);
    worst = std::max(worst, std::abs(energy(x) - e0));
  }
  return worst / std::abs(e0);
}

TEST(Plant, PprKineticEnergyConservedInFreeMotionToRk4Accuracy) {
  Vec<double, 6> x0;
  x0 << 0, 0, 0.3, 0.5, -0.4, 2.0;  // spinning third link couples x, y and theta
  const double d1 = energy_drift(ppr_table1(), x0, 0.02, 10);
  const double d2 = energy_drift(ppr_table1(), x0, 0.01, 10);
  EXPECT_LT(d1, 1e-6);
  EXPECT_GT(d1 / d2, 10.0);  // the drift is the RK4 error, O(h^4)
}

TEST(Plant, ArmTotalEnergyConservedUnderGravityToRk4Accuracy) {
  Vec<double, 4> x0;
  x0 << 0.4, -0.7, 1.0, -0.5;
  const double d1 = energy_drift(arm_example(), x0, 0.01, 5);
  const double d2 = energy_drift(arm_example(), x0, 0.005, 5);
  EXPECT_LT(d1, 1e-4);  // the arm swings through gravity fast: larger O(h^4) constant
  EXPECT_GT(d1 / d2, 10.0);
}

TEST(Plant, Rk4ConvergesAtFourthOrderOnThePpr) {
  const auto plant = ppr_table1();
  using X = Vec<double, 6>;
  // A smooth, time-varying input so the test exercises the forced, coupled dynamics.
  auto f = [&](double t, const X& x) {
    const Vec<double, 3> u(std::sin(t), 0.5 * std::cos(2 * t), 0.3 * std::sin(0.5 * t));
    X dx;
    dx << x.tail<3>(), model::acceleration(plant, Vec<double, 3>(x.head<3>()),
                                           Vec<double, 3>(x.tail<3>()), u,
                                           Vec<double, 3>(0.1, -0.2, 0.3));
    return dx;
  };
  auto solve = [&](double h) {
    X x;
    x << 0, 0, 0, 0.2, 0.1, 1.5;
    const int steps = static_cast<int>(std::round(4.0 / h));
    for (int k = 0; k < steps; ++k) x = sim::rk4_step(f, k * h, x, h);
    return x;
  };
  const X exact = solve(0.2 / 256);
  const double e1 = (solve(0.2) - exact).norm(), e2 = (solve(0.1) - exact).norm(),
               e3 = (solve(0.05) - exact).norm();
  EXPECT_NEAR(e1 / e2, 16.0, 4.0);
  EXPECT_NEAR(e2 / e3, 16.0, 2.5);
}

// Every size up to kMaxDof (the adjugate for 2 and 3, LDL^T above), on SPD matrices with a
// condition number of about 100, against Eigen's LDL^T; only the upper triangle is read.
template <int N>
void ExpectSolveSpdMatchesEigen() {
  std::srand(N);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat<double, N> Q = Mat<double, N>::Random().householderQr().householderQ();
    Vec<double, N> eig = Vec<double, N>::Random().cwiseAbs() * 99.0;
    eig(0) = 1.0;
    Mat<double, N> A = Q * eig.asDiagonal() * Q.transpose();
    const Vec<double, N> b = Vec<double, N>::Random();
    const Vec<double, N> want = A.ldlt().solve(b);
    A.template triangularView<Eigen::StrictlyLower>().setConstant(NAN);
    EXPECT_LT((model::solve_spd<double, N>(A, b) - want).norm(), 1e-13 * 100 * want.norm())
        << "N = " << N;
  }
}

TEST(Plant, SolveSpdMatchesEigen) {
  ExpectSolveSpdMatchesEigen<2>();
  ExpectSolveSpdMatchesEigen<3>();
  ExpectSolveSpdMatchesEigen<4>();
  ExpectSolveSpdMatchesEigen<6>();
}

TEST(Plant, MinInertiaEigenvalueDetectsSingularInertia) {
  EXPECT_GT(model::min_inertia_eigenvalue(ppr_table1()), 0.0);
  EXPECT_GT(model::min_inertia_eigenvalue(arm_example()), 0.0);
  model::PprRobot point_link{{5, 10, 15, 0.0, 0.0}};  // J3 = 0 at the joint: J = 0
  EXPECT_LE(model::min_inertia_eigenvalue(point_link), 1e-12);
}

}  // namespace

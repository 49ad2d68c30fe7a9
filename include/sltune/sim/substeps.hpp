// How many RK4 steps a sample needs. A plant's damping D (URDF joint damping, viscous friction,
// the slope of the smoothed Coulomb friction at rest) over a light link's inertia is a fast
// mode: M(q)^-1 D has eigenvalues of hundreds per second on a wrist, and RK4 at the control
// period h is stable only while |h lambda| stays inside its stability region (the real axis to
// -2.785; in every direction of the left half-plane to at least 2.61). `auto` takes the
// smallest N with (h / N) lambda <= kStableRate for the fastest mode over the run.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "sltune/model/any_plant.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::sim {

/// The |h lambda| `auto` keeps to: 24 % inside the smallest radius of RK4's stability region in
/// the left half-plane (2.61).
inline constexpr double kStableRate = 2.0;

/// The fastest rate [1/s] a run must integrate, and the coordinate its mode is on (the largest
/// entry of its eigenvector; -1: the closed loop's gains, on every coordinate).
struct Stiffness {
  double rate = 0;
  int coord = -1;
};

/// Configurations of a run where the plant is looked at: the initial one and the reference at
/// 16 evenly spaced samples.
template <int N>
void for_each_configuration(const Scenario& sc, const SimSettings& set, auto&& f) {
  Vec<double, N> q;
  for (int i = 0; i < N; ++i) q(i) = sc.q0[i];
  f(q);
  constexpr int kLooks = 16;
  for (int j = 0; j < kLooks; ++j) {
    const double t = set.step * std::round(static_cast<double>(j) * set.steps / (kLooks - 1));
    double rd, rdd;
    for (int i = 0; i < N; ++i) sc.reference[i].eval(t, q(i), rd, rdd);
    f(q);
  }
}

/// The largest eigenvalue of M(q)^-1 D(q) over the run, D = dF/dq' at q' = 0 (the Coriolis
/// terms, quadratic in q', drop out of the central difference): the plant's fastest mode, what
/// RK4 integrates under the held u of the sampled reading.
template <class Plant>
Stiffness plant_stiffness(const Plant& plant, const Scenario& sc, const SimSettings& set) {
  constexpr int N = Plant::kDof;
  using V = Vec<double, N>;
  using M = Mat<double, N>;
  Stiffness out;
  for_each_configuration<N>(sc, set, [&](const V& q) {
    constexpr double kDelta = 1e-6;  // rad/s or m/s
    M inertia, D;
    V F_plus, F_minus;
    for (int j = 0; j < N; ++j) {
      plant.dynamics(q, V(kDelta * V::Unit(j)), inertia, F_plus);
      plant.dynamics(q, V(-kDelta * V::Unit(j)), inertia, F_minus);
      D.col(j) = (F_plus - F_minus) / (2 * kDelta);
    }
    D = (0.5 * (D + D.transpose())).eval();
    if (!(D.cwiseAbs().maxCoeff() > 0)) return;
    const Eigen::GeneralizedSelfAdjointEigenSolver<M> eig(D, inertia);
    if (eig.info() != Eigen::Success) return;
    const double rate = eig.eigenvalues()(N - 1);
    if (rate > out.rate) {
      out.rate = rate;
      eig.eigenvectors().col(N - 1).cwiseAbs().maxCoeff(&out.coord);
    }
  });
  return out;
}

/// The fastest mode of the linear system [M 0; 0 B] x'' + [D -D; -D D] x' + [K -K; -K K] x = 0
/// of n links and their n motors: `inertia_inverse` the 2n x 2n inverse of its mass matrix,
/// `stiffness` and `damping` K and D (n each); the largest |eigenvalue| of its first-order
/// form, on the joint its eigenvector moves most (src/sim/problem.cpp: one eigen-solver for
/// every joint count).
Stiffness spring_modes(const Eigen::MatrixXd& inertia_inverse, const Eigen::VectorXd& stiffness,
                       const Eigen::VectorXd& damping);

/// Elastic joints (SimSettings::loop.elastic, sampled): spring_modes of the link side (M) and
/// the motors (B, the armature) over the run's configurations.
template <class Plant>
Stiffness elastic_stiffness(const Plant& plant, const Scenario& sc, const SimSettings& set) {
  Stiffness out;
  if constexpr (requires { plant.elastic(); }) {
    constexpr int N = Plant::kDof;
    using V = Vec<double, N>;
    const Plant link = plant.link_side();
    Eigen::VectorXd K(N), D(N);
    for (int i = 0; i < N; ++i) K(i) = plant.stiffness(i), D(i) = plant.transmission_damping(i);
    for_each_configuration<N>(sc, set, [&](const V& q) {
      Mat<double, N> M;
      V F;
      link.dynamics(q, V::Zero().eval(), M, F);
      Eigen::MatrixXd inv = Eigen::MatrixXd::Zero(2 * N, 2 * N);
      inv.topLeftCorner(N, N) = M.inverse();
      for (int i = 0; i < N; ++i) inv(N + i, N + i) = 1.0 / plant.armature(i);
      const Stiffness s = spring_modes(inv, K, D);
      if (s.rate > out.rate) out = s;
    });
  }
  return out;
}

/// The closed loop's fastest pole, for the continuous reading (which integrates the controller
/// too): the larger root of s^2 + k1 s + k2 at the case's design, k1 = max(k1d, k1_0),
/// k2 = max(k2d, k2_0).
inline double closed_loop_rate(const control::Design<double>& d) {
  const double k1 = std::abs(std::max(d.k1d, d.k1_0)), k2 = std::abs(std::max(d.k2d, d.k2_0));
  const double disc = k1 * k1 - 4 * k2;
  return disc >= 0 ? 0.5 * (k1 + std::sqrt(disc)) : std::sqrt(k2);
}

/// What a run of `plant` in `mode` must integrate: the plant's fastest mode, and in the
/// continuous reading the closed loop's pole where it is faster.
inline Stiffness with_mode(Stiffness plant, const Scenario& sc, Mode mode) {
  if (mode == Mode::kContinuous && closed_loop_rate(sc.design) > plant.rate)
    return {closed_loop_rate(sc.design), -1};
  return plant;
}

template <class Plant>
Stiffness stiffness(const Plant& plant, const Scenario& sc, const SimSettings& set, Mode mode);

/// stiffness() of the plant as it is, without the case's part in its hand.
template <class Plant>
Stiffness stiffness_as_is(const Plant& plant, const Scenario& sc, const SimSettings& set,
                          Mode mode) {
  const Stiffness rigid = with_mode(plant_stiffness(plant, sc, set), sc, mode);
  if constexpr (requires { plant.elastic(); }) {
    if (mode != Mode::kSampled || !set.loop.elastic) return rigid;
    // The link's own damping now acts on the link's inertia alone, without the motor's.
    const Stiffness link = plant_stiffness(plant.link_side(), sc, set);
    const Stiffness spring = elastic_stiffness(plant, sc, set);
    return spring.rate > std::max(rigid.rate, link.rate) ? spring
           : link.rate > rigid.rate                      ? link
                                                         : rigid;
  }
  return rigid;
}

/// The fastest mode of `plant` over a run of case `sc` in `mode`: with a grasp, the faster of
/// the arm without and with its part.
template <class Plant>
Stiffness stiffness(const Plant& plant, const Scenario& sc, const SimSettings& set, Mode mode) {
  const Stiffness as_is = stiffness_as_is(plant, sc, set, mode);
  if (!sc.grasp.active()) return as_is;
  const Stiffness held = stiffness_as_is(holding_part(plant), sc, set, mode);
  return held.rate > as_is.rate ? held : as_is;
}

inline Stiffness stiffness(const model::AnyPlant& plant, const Scenario& sc, const SimSettings& set,
                           Mode mode) {
  return std::visit([&](const auto& p) { return stiffness(p, sc, set, mode); }, plant);
}

/// The smallest N with (step / N) rate <= kStableRate.
inline int substeps_for(double rate, double step) {
  return std::max(1, static_cast<int>(std::ceil(rate * step / kStableRate - 1e-12)));
}

/// The substeps a run of `plant` uses in `mode`: settings.substeps, or (0) what it needs.
template <class Plant>
int substeps(const Plant& plant, const Scenario& sc, const SimSettings& set, Mode mode) {
  return set.substeps > 0 ? set.substeps
                          : substeps_for(stiffness(plant, sc, set, mode).rate, set.step);
}

}  // namespace sltune::sim

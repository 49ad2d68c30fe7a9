// Internal: the definition of sim::rollout, the reference implementation. Included by
// src/sim/rollout.cpp and the URDF files the build generates from urdf_instances.cpp.in, which
// instantiate it for every plant of SLTUNE_PLANTS with double and Jet8.
#pragma once

#include <cmath>

#include "rollout_stats.hpp"
#include "sltune/sim/real_loop.hpp"
#include "sltune/sim/rk4.hpp"
#include "sltune/sim/robot.hpp"
#include "sltune/sim/rollout.hpp"
#include "sltune/sim/substeps.hpp"

namespace sltune::sim {

template <class Plant, typename T>
Robot<Plant, T>::Robot(const Plant& truth, const Scenario& sc, const SimSettings& set, int n_sub)
    : link_(truth),
      sc_(sc),
      set_(set),
      n_sub_(n_sub),
      key_(plant_key(truth.p)),
      loop_(set, sc, n_sub, &key_),
      elastic_(false) {
  if constexpr (kCanFlex)
    if (set.loop.elastic) {
      elastic_ = true;
      link_ = truth.link_side();
      for (int i = 0; i < N; ++i) motor_[i] = truth.armature(i);
    }
  if (sc.grasp.active()) held_ = holding_part(link_);
  for (int i = 0; i < N; ++i) {
    q_(i) = T(sc.q0[i]);
    qd_(i) = T(sc.qd0[i]);
  }
  if constexpr (kCanFlex)
    if (elastic_) elastic_start(plant_at(0.0), q_, qd_, th_, thd_);
}

template <class Plant, typename T>
const Plant& Robot<Plant, T>::plant_at(double t) const {
  return held_ && sc_.grasp.holds(t) ? *held_ : link_;
}

template <class Plant, typename T>
void Robot<Plant, T>::read(V& q_meas, V& qd_meas) {
  loop_.measure(k_, q_, qd_, q_meas, qd_meas);
}

template <class Plant, typename T>
void Robot<Plant, T>::command(const V& u) {
  loop_.command(u);
}

template <class Plant, typename T>
void Robot<Plant, T>::advance() {
  const double h = set_.step, hs = h / n_sub_, t = k_ * h;
  // The grid point of time tx within the sample (LoopRun::torque).
  auto point = [&](double tx) { return static_cast<int>(std::lround((tx - t) / (0.5 * hs))); };
  bool stepped = false;
  if constexpr (kCanFlex)
    if (elastic_) {
      using Z = Vec<T, 4 * N>;
      auto f = [&](double tx, const Z& z) {
        const Plant& link = plant_at(tx);
        const auto k = link.config(V(z.template segment<N>(0)));
        return elastic_rates(
            link, motor_, k, z, loop_.torque(point(tx)), sc_.disturbance.at<N>(tx),
            [&](const V& tau) { return sc_.disturbance.pushed(link, k, tau, tx); });
      };
      Z z;
      z << q_, qd_, th_, thd_;
      for (int j = 0; j < n_sub_; ++j) {
        const double ts = t + j * hs;
        z = rk4_step(f, ts + 0.5 * hs, j + 1 == n_sub_ ? (k_ + 1) * h : ts + hs, z, hs, f(ts, z));
      }
      q_ = z.template segment<N>(0);
      qd_ = z.template segment<N>(N);
      th_ = z.template segment<N>(2 * N);
      thd_ = z.template segment<N>(3 * N);
      stepped = true;
    }
  if (!stepped) {
    using X = Vec<T, 2 * N>;
    auto f = [&](double tx, const X& xs) {
      const Plant& link = plant_at(tx);
      const auto k = link.config(V(xs.template segment<N>(0)));
      X dx;
      dx << xs.template segment<N>(N),
          model::acceleration(link, k, V(xs.template segment<N>(N)),
                              sc_.disturbance.pushed(link, k, loop_.torque(point(tx)), tx),
                              sc_.disturbance.at<N>(tx));
      return dx;
    };
    X x;
    x << q_, qd_;
    for (int j = 0; j < n_sub_; ++j) {
      const double ts = t + j * hs;
      x = rk4_step(f, ts + 0.5 * hs, j + 1 == n_sub_ ? (k_ + 1) * h : ts + hs, x, hs, f(ts, x));
    }
    q_ = x.template segment<N>(0);
    qd_ = x.template segment<N>(N);
  }
  loop_.end_sample(2 * n_sub_);
  ++k_;
}

namespace detail {

template <typename T, int N>
void record(Trace& trace, int k, double t, const Vec<T, N>& q, const Vec<T, N>& qd,
            const Vec<double, N>& r, const Vec<T, N>& u, const T& k1, const T& k2,
            const Vec<T, N>& dhat) {
  double* row = trace.rows.row(k).data();
  *row++ = t;
  for (const Vec<T, N>* v : {&q, &qd})
    for (int i = 0; i < N; ++i) *row++ = value_of((*v)(i));
  for (int i = 0; i < N; ++i) *row++ = r(i);
  for (int i = 0; i < N; ++i) *row++ = value_of(u(i));
  *row++ = value_of(k1);
  *row++ = value_of(k2);
  for (int i = 0; i < N; ++i) *row++ = value_of(dhat(i));
  trace.used = k + 1;
}

/// The loop's columns of row k (Trace::loop): what the controller read, what the joint got.
template <typename T, int N>
void record_loop(Trace& trace, int k, const Vec<T, N>& qm, const Vec<T, N>& qdm,
                 const Vec<T, N>& torque) {
  double* row = trace.rows.row(k).data() + 1 + 5 * N + 2;
  for (const Vec<T, N>* v : {&qm, &qdm, &torque})
    for (int i = 0; i < N; ++i) *row++ = value_of((*v)(i));
}

template <typename T, int S>
bool state_ok(const Vec<T, S>& z, int n_bounded, double bound) {
  for (int i = 0; i < S; ++i)
    if (!Lanes<T>::ok(z(i), i < n_bounded, bound)) return false;
  return true;
}

template <int N>
void reference_at(const Scenario& sc, double t, Vec<double, N>& r, Vec<double, N>& rd,
                  Vec<double, N>& rdd) {
  for (int i = 0; i < N; ++i) sc.reference[i].eval(t, r(i), rd(i), rdd(i));
}

/// The sampled reading: the controller at t_k on what it reads, the plant (sim::Robot) integrated
/// over the sample under the torque its command gives; with a real arm's loop
/// (SimSettings::loop) the reading goes through the sensing, the command through the delay and
/// the drive, and elastic joints add the motors' state (as the fast path's run_loop). The trace
/// records the true q and q'.
template <class Plant, typename T>
RolloutResult<T> rollout_sampled(const Plant& truth, const Plant& nominal, const Scenario& sc,
                                 const SimSettings& set, const control::Design<T>& d, int n_sub,
                                 Accumulator<T, Plant::kDof>& acc, Trace* trace) {
  constexpr int N = Plant::kDof;
  using V = Vec<T, N>;
  using Vd = Vec<double, N>;
  const double h = set.step;
  const int K = set.steps;
  Robot<Plant, T> robot(truth, sc, set, n_sub);
  V dhat;
  for (int i = 0; i < N; ++i) dhat(i) = T(sc.dhat0[i]);
  T k1 = d.k1_0, k2 = d.k2_0;
  if (set.sampled_gain > 0) acc.track_sampled(d, set.sampled_gain);
  Vd r, rd, rdd;
  V e2_prev = V::Zero();
  auto finish = [&](int k_failed) {
    if (k_failed >= 0) acc.fail(true, k_failed);
    return acc.result(0);
  };
  for (int k = 0;; ++k) {
    const double t = k * h;
    reference_at<N>(sc, t, r, rd, rdd);
    V qm, qdm;
    robot.read(qm, qdm);
    const V e1 = r.template cast<T>() - qm, e2 = rd.template cast<T>() - qdm;
    const V e2dot = k == 0 ? V::Zero().eval() : ((e2 - e2_prev) / h).eval();
    const V u = control::sl_control(nominal, qm, qdm, e1, e2, rdd, k1, k2, dhat);
    acc.add(true, k, robot.q(), robot.qd(), V(r.template cast<T>() - robot.q()), u, k1, k2, dhat,
            control::condition21_margin(d, k1, k2));
    if (trace != nullptr) record(*trace, k, t, robot.q(), robot.qd(), r, u, k1, k2, dhat);
    if (k == K) {
      if (trace != nullptr && trace->loop) record_loop(*trace, k, qm, qdm, robot.torque());
      return finish(-1);
    }
    const auto rates = control::learning_rates(d, e1, e2, e2dot);
    k1 += h * rates.k1dot;
    k2 += h * rates.k2dot;
    dhat += h * rates.dhatdot;
    e2_prev = e2;
    robot.command(u);
    if (trace != nullptr && trace->loop) record_loop(*trace, k, qm, qdm, robot.torque());
    robot.advance();
    Vec<T, 2 * N + 2 + N> all;
    all << robot.q(), robot.qd(), k1, k2, dhat;
    if (!state_ok(all, 2 * N, set.max_abs_state) || robot.runaway()) return finish(k);
  }
}

}  // namespace detail

template <class Plant, typename T>
RolloutResult<T> rollout(const Plant& truth, const Plant& nominal, const Scenario& sc,
                         const SimSettings& set, const control::Design<T>& d, Trace* trace) {
  constexpr int N = Plant::kDof;
  using V = Vec<T, N>;
  using Vd = Vec<double, N>;
  const double h = set.step;
  const int K = set.steps;
  const int n_sub = substeps(truth, sc, set, set.mode);
  Accumulator<T, N> acc(set, sc, true);
  if (set.bandwidth > 0) acc.track_bandwidth(d, set.bandwidth);
  if (set.mode == Mode::kSampled)
    return detail::rollout_sampled(truth, nominal, sc, set, d, n_sub, acc, trace);

  // The continuous reading: z = (q, q', k1, k2, d_hat), all integrated by RK4.
  const double hs = h / n_sub;
  // Substep j of sample k starts at t_k + j hs and ends at t_{k+1} when it is the last.
  auto sub_end = [&](int k, int j) { return j + 1 == n_sub ? (k + 1) * h : k * h + (j + 1) * hs; };
  auto observe = [&](int k, const V& q, const V& qd, const Vd& r, const V& u, const T& k1,
                     const T& k2, const V& dhat) {
    acc.add(true, k, q, qd, r.template cast<T>() - q, u, k1, k2, dhat,
            control::condition21_margin(d, k1, k2));
    if (trace != nullptr) {
      detail::record(*trace, k, k * h, q, qd, r, u, k1, k2, dhat);
      if (trace->loop) detail::record_loop(*trace, k, q, qd, u);  // the continuous reading's
    }
  };
  auto finish = [&](int k_failed) {
    if (k_failed >= 0) acc.fail(true, k_failed);
    return acc.result(0);
  };

  V q, qd, dhat;
  for (int i = 0; i < N; ++i) {
    q(i) = T(sc.q0[i]);
    qd(i) = T(sc.qd0[i]);
    dhat(i) = T(sc.dhat0[i]);
  }
  T k1 = d.k1_0, k2 = d.k2_0;
  Vd r;
  constexpr int S = 3 * N + 2;
  using Z = Vec<T, S>;
  Z z;
  z << q, qd, k1, k2, dhat;
  const HandPlant<Plant> hand(truth, sc.grasp);
  // The closed loop; at a sample, also returns u and r (the first RK4 stage is the sample).
  auto f = [&](double t, const Z& x, V* u_out = nullptr, Vd* r_out = nullptr) {
    const V qx = x.template segment<N>(0), qdx = x.template segment<N>(N);
    const T k1x = x(2 * N), k2x = x(2 * N + 1);
    const V dhx = x.template segment<N>(2 * N + 2);
    Vd rx, rdx, rddx;
    detail::reference_at<N>(sc, t, rx, rdx, rddx);
    const V e1 = rx.template cast<T>() - qx, e2 = rdx.template cast<T>() - qdx;
    const auto config = nominal.config(qx);
    const V u = control::sl_control(nominal, config, qdx, e1, e2, rddx, k1x, k2x, dhx);
    const Plant& plant = hand.at(t);
    const V qdd = model::acceleration(
        plant, config, qdx, sc.disturbance.pushed(plant, config, u, t), sc.disturbance.at<N>(t));
    const auto rates = control::learning_rates(d, e1, e2, V(rddx.template cast<T>() - qdd));
    if (u_out != nullptr) *u_out = u;
    if (r_out != nullptr) *r_out = rx;
    Z dz;
    dz << qdx, qdd, rates.k1dot, rates.k2dot, rates.dhatdot;
    return dz;
  };
  for (int k = 0;; ++k) {
    const double t = k * h;
    V u;
    const Z s1 = f(t, z, &u, &r);
    observe(k, z.template segment<N>(0), z.template segment<N>(N), r, u, z(2 * N), z(2 * N + 1),
            z.template segment<N>(2 * N + 2));
    if (k == K) return finish(-1);
    for (int j = 0; j < n_sub; ++j) {
      const double ts = t + j * hs;
      z = rk4_step([&](double tx, const Z& zs) { return f(tx, zs); }, ts + 0.5 * hs, sub_end(k, j),
                   z, hs, j == 0 ? s1 : f(ts, z));
    }
    if (!detail::state_ok(z, 2 * N, set.max_abs_state)) return finish(k);
  }
}

}  // namespace sltune::sim

// Each plant's Robot is instantiated with its rollouts: the files that instantiate
// SLTUNE_ROLLOUT_TEMPLATES (rollout.cpp, the generated URDF ones) include this one.
#undef SLTUNE_ROLLOUT_TEMPLATES
#define SLTUNE_ROLLOUT_TEMPLATES(P, EXTERN)  \
  SLTUNE_ROLLOUT_TEMPLATE(P, double, EXTERN) \
  SLTUNE_ROLLOUT_TEMPLATE(P, Jet8, EXTERN)   \
  SLTUNE_ROBOT_TEMPLATE(P, EXTERN)

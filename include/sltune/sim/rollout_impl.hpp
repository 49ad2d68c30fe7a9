// Definition of sim::rollout. Included by src/sim/rollout.cpp, which instantiates it for the
// shipped plants with double and Jet7; include it yourself only for another plant or scalar.
#pragma once

#include <algorithm>
#include <cmath>

#include "sltune/sim/rk4.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::sim {
namespace detail {

/// Accumulates the statistics of one run sample by sample.
template <typename T, int N>
class Observer {
 public:
  Observer(const SimSettings& s, RolloutResult<T>& out, Trace* trace, T* per_sample)
      : h_(s.step), settle_k_(static_cast<int>(std::ceil(s.settling_time / s.step - 1e-9))),
        out_(out), trace_(trace), per_sample_(per_sample) {
    for (ErrorStats<T>* w : {&out.whole, &out.settled}) {
      w->ise = VecX<T>::Zero(N);
      w->sum_sq = VecX<T>::Zero(N);
      w->max_abs = VecX<T>::Zero(N);
    }
    out.peak_u = VecX<T>::Zero(N);
    out.effort = VecX<T>::Zero(N);
  }

  void operator()(int k, double t, const Vec<T, N>& q, const Vec<T, N>& qd,
                  const Vec<double, N>& r, const Vec<T, N>& e1, const Vec<T, N>& u, const T& k1,
                  const T& k2, const Vec<T, N>& dhat, const T& margin) {
    using std::abs;
    const Vec<T, N> e_sq = e1.cwiseProduct(e1), u_sq = u.cwiseProduct(u);
    add(out_.whole, e_sq, e1, k > 0);
    if (k >= settle_k_) add(out_.settled, e_sq, e1, k > settle_k_);
    for (int i = 0; i < N; ++i) {
      if (k > 0) out_.effort(i) += 0.5 * h_ * (prev_u_sq_(i) + u_sq(i));
      out_.peak_u(i) = std::max(out_.peak_u(i), T(abs(u(i))));
    }
    out_.margin_min = k == 0 ? margin : std::min(out_.margin_min, margin);
    prev_e_sq_ = e_sq;
    prev_u_sq_ = u_sq;
    out_.samples = k + 1;
    out_.final_error = e1;
    out_.final_k1 = k1;
    out_.final_k2 = k2;
    out_.final_dhat = dhat;
    if (per_sample_ != nullptr) {
      T* row = per_sample_ + 2 * N * k;
      for (int i = 0; i < N; ++i) row[i] = e1(i), row[N + i] = u(i);
    }
    if (trace_ != nullptr) {
      double* row = trace_->rows.row(k).data();
      *row++ = t;
      for (const Vec<T, N>* v : {&q, &qd})
        for (int i = 0; i < N; ++i) *row++ = value_of((*v)(i));
      for (int i = 0; i < N; ++i) *row++ = r(i);
      for (int i = 0; i < N; ++i) *row++ = value_of(u(i));
      *row++ = value_of(k1);
      *row++ = value_of(k2);
      for (int i = 0; i < N; ++i) *row++ = value_of(dhat(i));
      trace_->used = k + 1;
    }
  }

 private:
  void add(ErrorStats<T>& w, const Vec<T, N>& e_sq, const Vec<T, N>& e1, bool has_prev) {
    using std::abs;
    for (int i = 0; i < N; ++i) {
      if (has_prev) w.ise(i) += 0.5 * h_ * (prev_e_sq_(i) + e_sq(i));
      w.sum_sq(i) += e_sq(i);
      w.max_abs(i) = std::max(w.max_abs(i), T(abs(e1(i))));
    }
    ++w.samples;
  }

  double h_;
  int settle_k_;
  RolloutResult<T>& out_;
  Trace* trace_;
  T* per_sample_;
  Vec<T, N> prev_e_sq_, prev_u_sq_;
};

template <typename T, int S>
bool state_ok(const Vec<T, S>& z, int n_bounded, double bound) {
  for (int i = 0; i < S; ++i) {
    const double v = value_of(z(i));
    if (!std::isfinite(v) || (i < n_bounded && std::abs(v) > bound)) return false;
  }
  return true;
}

template <int N>
void reference_at(const Scenario& sc, double t, Vec<double, N>& r, Vec<double, N>& rd,
                  Vec<double, N>& rdd) {
  for (int i = 0; i < N; ++i) sc.reference[i].eval(t, r(i), rd(i), rdd(i));
}

}  // namespace detail

template <class Plant, typename T>
RolloutResult<T> rollout(const Plant& truth, const Plant& nominal, const Scenario& sc,
                         const SimSettings& set, const control::Design<T>& d, Trace* trace,
                         T* per_sample) {
  constexpr int N = Plant::kDof;
  using V = Vec<T, N>;
  using Vd = Vec<double, N>;
  const double h = set.step;
  const int K = set.steps;

  RolloutResult<T> out;
  detail::Observer<T, N> observe(set, out, trace, per_sample);
  out.margin0 = control::condition21_margin(d, d.k1_0, d.k2_0);

  V q, qd, dhat;
  for (int i = 0; i < N; ++i) {
    q(i) = T(sc.q0[i]);
    qd(i) = T(sc.qd0[i]);
    dhat(i) = T(sc.dhat0[i]);
  }
  T k1 = d.k1_0, k2 = d.k2_0;
  Vd r, rd, rdd;

  if (set.mode == Mode::kContinuous) {
    // z = (q, q', k1, k2, d_hat), all integrated by RK4.
    constexpr int S = 3 * N + 2;
    using Z = Vec<T, S>;
    Z z;
    z << q, qd, k1, k2, dhat;
    // The closed loop; at a sample, also returns u and r (the first RK4 stage is the sample).
    auto f = [&](double t, const Z& x, V* u_out = nullptr, Vd* r_out = nullptr) {
      const V qx = x.template segment<N>(0), qdx = x.template segment<N>(N);
      const T k1x = x(2 * N), k2x = x(2 * N + 1);
      const V dhx = x.template segment<N>(2 * N + 2);
      Vd rx, rdx, rddx;
      detail::reference_at<N>(sc, t, rx, rdx, rddx);
      const V e1 = rx.template cast<T>() - qx, e2 = rdx.template cast<T>() - qdx;
      const V u = control::sl_control(nominal, qx, qdx, e1, e2, rddx, k1x, k2x, dhx);
      const V qdd = model::acceleration(truth, qx, qdx, u, sc.disturbance.at<N>(t));
      const auto rates = control::learning_rates<T, N>(d, e1, e2, rddx.template cast<T>() - qdd);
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
      const V qk = z.template segment<N>(0);
      observe(k, t, qk, z.template segment<N>(N), r, r.template cast<T>() - qk, u, z(2 * N),
              z(2 * N + 1), z.template segment<N>(2 * N + 2),
              control::condition21_margin(d, z(2 * N), z(2 * N + 1)));
      if (k == K) break;
      z = rk4_step([&](double ts, const Z& zs) { return f(ts, zs); }, t, z, h, s1);
      if (!detail::state_ok(z, 2 * N, set.max_abs_state)) {
        out.diverged = true;
        out.t_fail = (k + 1) * h;
        break;
      }
    }
    return out;
  }

  // Sampled-data implementation: controller at t_k, plant integrated under a zero-order hold.
  using X = Vec<T, 2 * N>;
  X x;
  x << q, qd;
  V e2_prev = V::Zero();
  for (int k = 0;; ++k) {
    const double t = k * h;
    detail::reference_at<N>(sc, t, r, rd, rdd);
    const V qk = x.template segment<N>(0), qdk = x.template segment<N>(N);
    const V e1 = r.template cast<T>() - qk, e2 = rd.template cast<T>() - qdk;
    const V e2dot = k == 0 ? V::Zero().eval() : ((e2 - e2_prev) / h).eval();
    const V u = control::sl_control(nominal, qk, qdk, e1, e2, rdd, k1, k2, dhat);
    observe(k, t, qk, qdk, r, e1, u, k1, k2, dhat, control::condition21_margin(d, k1, k2));
    if (k == K) break;
    const auto rates = control::learning_rates<T, N>(d, e1, e2, e2dot);
    k1 += h * rates.k1dot;
    k2 += h * rates.k2dot;
    dhat += h * rates.dhatdot;
    e2_prev = e2;
    auto f = [&](double ts, const X& xs) {
      X dx;
      dx << xs.template segment<N>(N),
          model::acceleration(truth, V(xs.template segment<N>(0)),
                                     V(xs.template segment<N>(N)), u, sc.disturbance.at<N>(ts));
      return dx;
    };
    x = rk4_step(f, t, x, h);
    Vec<T, 2 * N + 2 + N> all;
    all << x, k1, k2, dhat;
    if (!detail::state_ok(all, 2 * N, set.max_abs_state)) {
      out.diverged = true;
      out.t_fail = (k + 1) * h;
      break;
    }
  }
  return out;
}

}  // namespace sltune::sim

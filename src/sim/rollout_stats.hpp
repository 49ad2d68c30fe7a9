// What a rollout measures, sample by sample, shared by the reference rollout and the fast one:
// lane-wise operations (a plain scalar is one lane; a SIMD batch, src/sim/simd.hpp, several
// plants at once) and the Accumulator of a run's statistics.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "sltune/control/loop_poles.hpp"
#include "sltune/scalar.hpp"
#include "sltune/sim/lanes.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::sim {

/// The sampled loop's margin from control::sampled_loop's coefficients q: the smallest of
/// q4 / 8 (= 1 - a/2 + c (2 + s) / 4: k2 against the sample rate's limit), q3 / 8 (k1 and alpha_d
/// likewise) and the Hurwitz determinant over its first term,
/// R = (q1 q2 q3 - q1^2 q4 - q3^2 q0) / (q1 q2 q3), which tends to condition (21)'s margin over
/// (k2 + alpha_d)(k1 + alpha_d k2d) as h -> 0; below 0, R / (1 - R) (in (-1, 0)). Where q1, q2 or
/// q3 <= 0 it is -1 + the smallest of 0, q1/8, q2/8, q3/8, q4/8, so that the margin is
/// continuous and falls further as the loop moves away. Each term is at most 1 (with q4, q3 >
/// 0) and 0 on the limit: the margin is positive exactly when the loop is stable. With
/// alpha_d = 0, d_hat is a constant (q0 = 0, the root z = 1) and the margin that of (e, e').
template <typename T>
T sampled_margin(const std::array<T, 5>& q) {
  using L = Lanes<T>;
  const T zero(0.0), t1 = q[1] / 8.0, t2 = q[2] / 8.0, t3 = q[3] / 8.0, t4 = q[4] / 8.0;
  const T first = q[1] * q[2] * q[3];
  const T r = (first - q[1] * q[1] * q[4] - q[3] * q[3] * q[0]) / first;
  const T hurwitz = L::select(L::greater(zero, r), T(r / (1.0 - r)), r);
  const T outside = L::min(L::min(L::min(t1, t2), L::min(t3, t4)), zero) - 1.0;
  const auto valid =
      L::both(L::both(L::greater(q[1], zero), L::greater(q[2], zero)), L::greater(q[3], zero));
  return L::min(L::min(t4, t3), L::select(valid, hurwitz, outside));
}

/// The margin of a real polynomial of degree n (coefficients p[0..n], p[n] > 0) against the unit
/// circle, by the Schur-Cohn recursion: with rho = p_0 / p_n of each polynomial of the chain
/// p -> (p - rho p*) / z (p* the reversed one), the roots lie inside exactly when every
/// |rho| < 1. The margin is the smallest 1 - |rho| of the chain up to its first failure, that
/// one taken as (1 - |rho|) / |rho| (in (-1, 0)): positive exactly when the loop is stable, at
/// most 1, continuous across the limit. The loop of control::delayed_loop.
template <typename T>
T schur_margin(const control::LoopPolynomial<T>& poly) {
  auto p = poly.p;
  const int n = poly.degree;
  using L = Lanes<T>;
  const T zero(0.0), one(1.0);
  T margin = one;
  auto failed = L::greater(zero, one);  // no lane yet
  for (int deg = n; deg >= 1; --deg) {
    const T rho = p[0] / p[deg], mag = L::abs(rho);
    const auto out = L::greater(mag, one);
    const T term = L::select(out, T((one - mag) / mag), T(one - mag));
    margin = L::select(failed, margin, L::min(margin, term));
    failed = L::either(failed, out);
    const auto a = p;
    for (int j = 0; j < deg; ++j) p[j] = a[j + 1] - rho * a[deg - 1 - j];
  }
  return margin;
}

/// Accumulates the statistics of a run (of every lane of T) sample by sample. A lane is
/// measured while it is alive; `fail` records when it diverged.
template <typename T, int N>
class Accumulator {
 public:
  using L = Lanes<T>;
  using Mask = typename L::Mask;
  using V = Vec<T, N>;

  /// `windows` (optional, num_windows(s, window) * 2N entries): per window of `window` sample
  /// intervals, the trapezoidal integral of e_i^2 (N entries) then of u_i^2 (N entries), zeroed
  /// here.
  Accumulator(const SimSettings& s, const Scenario& sc, bool pulse, T* windows = nullptr,
              int window = 1)
      : h_(s.step),
        steps_(s.steps),
        sampled_(s.mode == Mode::kSampled),
        loop_delay_(s.loop.delay),
        settle_k_(static_cast<int>(std::ceil(s.settling_time / s.step - 1e-9))),
        windows_(windows),
        window_(window) {
    for (V* v : {&ise_, &sum_sq_, &max_abs_, &ise_s_, &sum_sq_s_, &max_abs_s_, &peak_u_, &effort_,
                 &prev_e_sq_, &prev_u_sq_, &final_error_, &final_dhat_})
      v->setConstant(T(0.0));
    died_.fill(-1);
    if (windows_ != nullptr)
      for (int i = 0; i < (s.steps + window - 1) / window * 2 * N; ++i) windows_[i] = T(0.0);
    if (pulse && !sc.disturbance.pulses.empty()) {
      const Pulse& p = sc.disturbance.pulses.front();
      pulse_coord_ = p.coord;
      pulse_t0_ = p.t0;
      // The error level before the pulse: over the last 5 s before it, not before settling.
      pulse_from_ = std::clamp(std::max(s.settling_time, p.t0 - 5.0), 0.0, p.t0);
    }
  }

  /// Sample k (at t = k h) of the lanes in `alive`: the true coordinates q and velocities qd,
  /// the error e1 = r - q.
  void add(Mask alive, int k, const V& q, const V& qd, const V& e1, const V& u, const T& k1,
           const T& k2, const V& dhat, const T& margin) {
    if (k == 0) {
      q_min_ = q_max_ = q;
      peak_qd_ = qd.cwiseAbs();
    } else {
      for (int i = 0; i < N; ++i) {
        q_min_(i) = L::select(alive, L::min(q_min_(i), q(i)), q_min_(i));
        q_max_(i) = L::select(alive, L::max(q_max_(i), q(i)), q_max_(i));
        peak_qd_(i) = L::select(alive, L::max(peak_qd_(i), L::abs(qd(i))), peak_qd_(i));
      }
    }
    const V e_sq = e1.cwiseProduct(e1), u_sq = u.cwiseProduct(u);
    for (int i = 0; i < N; ++i) {
      const T abs_e = L::abs(e1(i));
      if (k > 0) {
        const T de = 0.5 * h_ * (prev_e_sq_(i) + e_sq(i)),
                du = 0.5 * h_ * (prev_u_sq_(i) + u_sq(i));
        ise_(i) = L::select(alive, ise_(i) + de, ise_(i));
        effort_(i) = L::select(alive, effort_(i) + du, effort_(i));
        if (k > settle_k_) ise_s_(i) = L::select(alive, ise_s_(i) + de, ise_s_(i));
        if (windows_ != nullptr) {
          T* w = windows_ + 2 * N * ((k - 1) / window_);
          w[i] = L::select(alive, w[i] + de, w[i]);
          w[N + i] = L::select(alive, w[N + i] + du, w[N + i]);
        }
      }
      sum_sq_(i) = L::select(alive, sum_sq_(i) + e_sq(i), sum_sq_(i));
      max_abs_(i) = L::select(alive, L::max(max_abs_(i), abs_e), max_abs_(i));
      if (k >= settle_k_) {
        sum_sq_s_(i) = L::select(alive, sum_sq_s_(i) + e_sq(i), sum_sq_s_(i));
        max_abs_s_(i) = L::select(alive, L::max(max_abs_s_(i), abs_e), max_abs_s_(i));
      }
      peak_u_(i) = L::select(alive, L::max(peak_u_(i), L::abs(u(i))), peak_u_(i));
    }
    if (k == 0) {
      margin0_ = margin_min_ = margin;
    } else {
      margin_min_ = L::select(alive, L::min(margin_min_, margin), margin_min_);
    }
    if (bandwidth_ > 0) {
      const T m = schur_margin(
          control::bandwidth_polynomial(alpha_d_, k1d_, k2d_, k1, k2, bandwidth_, learns_));
      if (k == 0) {
        bandwidth_min_ = m;
        fastest_k1_ = k1;
        fastest_k2_ = k2;
      } else {
        const auto lower = L::both(alive, L::greater(bandwidth_min_, m));
        bandwidth_min_ = L::select(lower, m, bandwidth_min_);
        fastest_k1_ = L::select(lower, k1, fastest_k1_);
        fastest_k2_ = L::select(lower, k2, fastest_k2_);
      }
    }
    if (gain_ > 0) {
      const T m =
          loop_delay_ == 0
              ? sampled_margin(control::sampled_loop(alpha_d_, k1d_, k2d_, k1, k2, h_, gain_))
              : schur_margin(control::delayed_loop(alpha_d_, k1d_, k2d_, k1, k2, h_, gain_,
                                                   loop_delay_, learns_));
      sampled_min_ = k == 0 ? m : L::select(alive, L::min(sampled_min_, m), sampled_min_);
    }
    if (pulse_coord_ >= 0) watch_pulse(alive, k * h_, L::abs(e1(pulse_coord_)));
    prev_e_sq_ = e_sq;
    prev_u_sq_ = u_sq;
    for (int i = 0; i < N; ++i) {
      final_error_(i) = L::select(alive, e1(i), final_error_(i));
      final_dhat_(i) = L::select(alive, dhat(i), final_dhat_(i));
    }
    final_k1_ = L::select(alive, k1, final_k1_);
    final_k2_ = L::select(alive, k2, final_k2_);
  }

  /// Also measure the sampled loop's margin (sampled_margin; with the loop's delay,
  /// schur_margin of the delayed loop) at each sample, at gain margin `gain`.
  template <typename D>
  void track_sampled(const control::Design<D>& d, double gain) {
    keep(d);
    gain_ = gain;
  }

  /// Also measure the margin of the learned loop's bandwidth against W [rad/s], > 0 while
  /// every pole is slower than W: in the continuous reading the smallest over the samples of
  /// schur_margin of control::bandwidth_polynomial at the sample's gains (k1, k2); in the
  /// sampled one control::sampled_bandwidth_margin, of the sampled loop's own poles with its
  /// delay, at the gains of the sample where the continuous loop is fastest.
  template <typename D>
  void track_bandwidth(const control::Design<D>& d, double W) {
    keep(d);
    bandwidth_ = W;
  }

  /// The lanes in `failed` diverged in the step after sample k.
  void fail(Mask failed, int k) {
    for (int l = 0; l < L::kWidth; ++l)
      if (L::lane(failed, l) && died_[l] < 0) died_[l] = k;
  }

  /// What lane `l` measured.
  RolloutResult<typename L::Scalar> result(int l) const {
    using S = typename L::Scalar;
    RolloutResult<S> r;
    r.diverged = died_[l] >= 0;
    r.samples = r.diverged ? died_[l] + 1 : steps_ + 1;
    if (r.diverged) r.t_fail = (died_[l] + 1) * h_;
    auto get = [l](const V& v) {
      VecX<S> out(N);
      for (int i = 0; i < N; ++i) out(i) = L::get(v(i), l);
      return out;
    };
    r.whole = {get(ise_), get(sum_sq_), get(max_abs_), r.samples};
    r.settled = {get(ise_s_), get(sum_sq_s_), get(max_abs_s_), std::max(0, r.samples - settle_k_)};
    r.peak_u = get(peak_u_);
    r.q_min = get(q_min_);
    r.q_max = get(q_max_);
    r.peak_qd = get(peak_qd_);
    r.effort = get(effort_);
    r.final_error = get(final_error_);
    r.final_dhat = get(final_dhat_);
    r.final_k1 = L::get(final_k1_, l);
    r.final_k2 = L::get(final_k2_, l);
    r.margin0 = L::get(margin0_, l);
    r.margin_min = L::get(margin_min_, l);
    if (gain_ > 0) r.sampled_margin_min = L::get(sampled_min_, l);
    if (bandwidth_ > 0)
      r.bandwidth_margin_min = sampled_ ? control::sampled_bandwidth_margin(
                                              L::get(alpha_d_, l), L::get(k1d_, l), L::get(k2d_, l),
                                              L::get(fastest_k1_, l), L::get(fastest_k2_, l), h_,
                                              loop_delay_, bandwidth_)
                                        : L::get(bandwidth_min_, l);
    if (pulse_coord_ >= 0 && !r.diverged) {
      r.pulse_peak = value_of(L::get(pulse_peak_, l));
      const double last_out = value_of(L::get(last_out_, l));
      r.recovery = last_out < 0              ? 0.0
                   : last_out >= steps_ * h_ ? std::numeric_limits<double>::infinity()
                                             : last_out + h_ - pulse_t0_;
    }
    return r;
  }

 private:
  template <typename D>
  void keep(const control::Design<D>& d) {
    learns_ = value_of(d.alpha_d) != 0;
    // Not a Design<T>: its members' braces would take a batch's list of lanes.
    alpha_d_ = T(d.alpha_d);
    k1d_ = T(d.k1d);
    k2d_ = T(d.k2d);
  }

  void watch_pulse(Mask alive, double t, const T& e) {
    if (t >= pulse_from_ && t < pulse_t0_) before_ = L::select(alive, L::max(before_, e), before_);
    if (t < pulse_t0_) return;
    pulse_peak_ = L::select(alive, L::max(pulse_peak_, e), pulse_peak_);
    const Mask out = L::both(alive, L::greater(e, before_ + kRecoveryTolerance));
    last_out_ = L::select(out, T(t), last_out_);
  }

  double h_;
  int steps_;
  bool sampled_;
  int loop_delay_, settle_k_;
  T* windows_;
  int window_;
  V ise_, sum_sq_, max_abs_, ise_s_, sum_sq_s_, max_abs_s_, peak_u_, effort_;
  V prev_e_sq_, prev_u_sq_, final_error_, final_dhat_, q_min_, q_max_, peak_qd_;
  T final_k1_ = T(0.0), final_k2_ = T(0.0), margin0_ = T(0.0), margin_min_ = T(0.0);
  T alpha_d_ = T(0.0), k1d_ = T(0.0), k2d_ = T(0.0);  // the design's, when tracking
  double gain_ = 0, bandwidth_ = 0;
  T bandwidth_min_ = T(0.0), fastest_k1_ = T(0.0), fastest_k2_ = T(0.0);
  bool learns_ = true;
  T sampled_min_ = T(0.0);
  std::array<int, L::kWidth> died_;
  int pulse_coord_ = -1;
  double pulse_t0_ = 0, pulse_from_ = 0;
  T before_ = T(0.0), pulse_peak_ = T(0.0), last_out_ = T(-1.0);  // not T{x}: a batch's braces
                                                                  // take a list of lanes
};

}  // namespace sltune::sim

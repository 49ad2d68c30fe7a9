// The simple-learning (SL) controller of the paper: the feedback-linearising law (8) on the
// nominal model, the gradient-descent update rules (13)-(14) for k1, k2 and d-hat, and the
// Routh-Hurwitz stability condition (21).
#pragma once

#include <array>
#include <string_view>

#include "sltune/model/plant.hpp"
#include "sltune/scalar.hpp"

namespace sltune::control {

/// The SL design parameters: desired error dynamics (k1d, k2d), learning rates
/// (alpha1, alpha2, alpha_d) and initial gains (k1_0, k2_0).
template <typename T>
struct Design {
  static constexpr int kSize = 7;
  static constexpr std::array<std::string_view, kSize> kNames{"k1d",     "k2d",  "alpha1", "alpha2",
                                                              "alpha_d", "k1_0", "k2_0"};
  T k1d{1}, k2d{1}, alpha1{0}, alpha2{0}, alpha_d{0}, k1_0{1}, k2_0{1};
  static constexpr std::array<T Design::*, kSize> kMembers{
      &Design::k1d,     &Design::k2d,  &Design::alpha1, &Design::alpha2,
      &Design::alpha_d, &Design::k1_0, &Design::k2_0};

  T& operator[](int i) { return this->*kMembers[i]; }
  const T& operator[](int i) const { return this->*kMembers[i]; }

  template <typename U>
  Design<U> cast() const {
    Design<U> out;
    for (int i = 0; i < kSize; ++i) out[i] = U((*this)[i]);
    return out;
  }
};

/// Margin of condition (21): (k2 + alpha_d)(k1 + alpha_d k2d) - k1d alpha_d. The error system
/// (20) is Hurwitz at gains (k1, k2) exactly when the margin is positive (gains and rates > 0).
template <typename D, typename T>
T condition21_margin(const Design<D>& d, const T& k1, const T& k2) {
  return (k2 + d.alpha_d) * (k1 + d.alpha_d * d.k2d) - d.k1d * d.alpha_d;
}

/// The per-sample loop of the `sampled` reading at step h with the gains (k1, k2) held (docs/
/// controller.md derives it): on the feedback-linearised error, a zero-order hold of u, the
/// backward difference of e2 in (11) and the Euler step of d_hat make a linear loop in
/// (e1, e2, d_hat - d, e2') whose characteristic polynomial is
///   p(z) = z^4 + (a + b/2 - 3) z^3 + (3 - 2a + c (1 + s + r/2)) z^2
///          + (a - b/2 - 1 - c (2 + s - r/2)) z + c,
/// a = G h k2, b = G h^2 k1, c = G h alpha_d (the loop's gains through the plant, times a gain
/// margin G), s = h k2d, r = h^2 k1d. These are the coefficients q4 ... q0 of its bilinear
/// transform q(w) = (1 - w)^4 p((1 + w) / (1 - w)): p's roots lie inside the unit circle exactly
/// when q is Hurwitz (Lienard-Chipart: q4, q3, q2, q0 > 0 and q1 q2 q3 > q1^2 q4 + q3^2 q0).
template <typename D, typename T>
std::array<T, 5> sampled_loop(const D& alpha_d, const D& k1d, const D& k2d, const T& k1,
                              const T& k2, double h, double G) {
  const T a = (G * h) * k2, b = (G * h * h) * k1;
  const auto c = (G * h) * alpha_d, s = h * k2d, r = (h * h) * k1d;
  return {T(c * r), T(2.0 * b + c * (2.0 * s - r)), T(4.0 * a + c * (4.0 - r - 2.0 * s)),
          T(8.0 - 2.0 * b - c * (8.0 + 2.0 * s - r)), T(8.0 - 4.0 * a + 2.0 * c * (s + 2.0))};
}
template <typename D, typename T>
std::array<T, 5> sampled_loop(const Design<D>& d, const T& k1, const T& k2, double h, double G) {
  return sampled_loop(d.alpha_d, d.k1d, d.k2d, k1, k2, h, G);
}

/// The most samples of delay a loop may have (sim::RealLoop::delay).
inline constexpr int kMaxDelay = 10;

/// A characteristic polynomial: coefficients of z^0 ... z^degree (the rest 0).
template <typename T>
struct LoopPolynomial {
  std::array<T, kMaxDelay + 5> p;
  int degree = 0;
};

/// The per-sample loop of sampled_loop with the torque `delay` samples late (the reading at t_k
/// acts from t_{k+delay}): its characteristic polynomial (docs/controller.md derives it)
///   P(z) = z^(delay+1) (z - 1)^3 + a z (z - 1)^2 + b/2 z (z^2 - 1)
///          + c ((z - 1)^2 + s z (z - 1) + r/2 z (z + 1)),
/// with a, b, c, s, r as in sampled_loop; at delay 0 it is sampled_loop's p(z). Without d_hat's
/// learning (`learning` false: alpha_d = 0, d_hat constant) P has the roots 0 and 1 and the loop
/// is that of (e, e'): z^delay (z - 1)^2 + a (z - 1) + b/2 (z + 1), which this returns then.
template <typename D, typename T>
LoopPolynomial<T> delayed_loop(const D& alpha_d, const D& k1d, const D& k2d, const T& k1,
                               const T& k2, double h, double G, int delay, bool learning) {
  const T a = (G * h) * k2, b = (G * h * h) * k1;
  const auto c = (G * h) * alpha_d, s = h * k2d, r = (h * h) * k1d;
  LoopPolynomial<T> out;
  auto& p = out.p;
  p.fill(T(0.0));
  if (!learning) {
    p[0] = T(0.5 * b - a);
    p[1] = T(a + 0.5 * b);
    const double z2[3] = {1, -2, 1};  // z^delay (z - 1)^2
    for (int j = 0; j < 3; ++j) p[delay + j] += z2[j];
    out.degree = delay + 2;
    return out;
  }
  p[0] = T(c);
  p[1] = T(a - 0.5 * b - c * (2.0 + s - 0.5 * r));
  p[2] = T(-2.0 * a + c * (1.0 + s + 0.5 * r));
  p[3] = T(a + 0.5 * b);
  const double z3[4] = {-1, 3, -3, 1};  // z^(delay+1) (z - 1)^3
  for (int j = 0; j < 4; ++j) p[delay + 1 + j] += z3[j];
  out.degree = delay + 4;
  return out;
}

/// The learned loop's characteristic polynomial in the continuous reading, d_hat's learning
/// included: s^3 + (k2 + alpha_d) s^2 + (k1 + alpha_d k2d) s + alpha_d k1d (without learning,
/// `learning` false: s^2 + k2 s + k1), taken in z = s / W. Its roots lie inside the unit circle
/// (sim's schur_margin) exactly when every pole's natural frequency |s| is below W [rad/s]: the
/// loop's bandwidth against a limit (constraints.bandwidth).
template <typename D, typename T>
LoopPolynomial<T> bandwidth_polynomial(const D& alpha_d, const D& k1d, const D& k2d, const T& k1,
                                       const T& k2, double W, bool learning) {
  LoopPolynomial<T> out;
  auto& p = out.p;
  p.fill(T(0.0));
  if (!learning) {
    p[0] = T(k1 / (W * W));
    p[1] = T(k2 / W);
    p[2] = T(1.0);
    out.degree = 2;
    return out;
  }
  p[0] = T(alpha_d * k1d / (W * W * W));
  p[1] = T((k1 + alpha_d * k2d) / (W * W));
  p[2] = T((k2 + alpha_d) / W);
  p[3] = T(1.0);
  out.degree = 3;
  return out;
}

/// Control law (8) u = g^-1(-f + k1 e1 + k2 e2 + r'' - d_hat) on the nominal model, computed as
/// B^ u = F^ + M^ v with v = k1 e1 + k2 e2 + r'' - d_hat, which needs no inverse of M^. `k` is
/// the trigonometry of q (nominal.config(q)), shared with the plant's own dynamics.
template <class Plant, typename T, int N = Plant::kDof>
Vec<T, N> sl_control(const Plant& nominal, const typename Plant::template Config<T>& k,
                     const Vec<T, N>& qd, const Vec<T, N>& e1, const Vec<T, N>& e2,
                     const Vec<double, N>& rdd, const T& k1, const T& k2, const Vec<T, N>& dhat) {
  static_assert(Plant::kIdentityInput, "plants with B(q) != I need an input-matrix solve here");
  const Vec<T, N> v = k1 * e1 + k2 * e2 + rdd.template cast<T>() - dhat;
  if constexpr (requires { nominal.inverse_dynamics(k, qd, v); }) {
    return nominal.inverse_dynamics(k, qd, v);
  } else {
    Mat<T, N> M;
    Vec<T, N> F;
    nominal.dynamics(k, qd, M, F);
    return F + M * v;
  }
}

template <class Plant, typename T, int N = Plant::kDof>
Vec<T, N> sl_control(const Plant& nominal, const Vec<T, N>& q, const Vec<T, N>& qd,
                     const Vec<T, N>& e1, const Vec<T, N>& e2, const Vec<double, N>& rdd,
                     const T& k1, const T& k2, const Vec<T, N>& dhat) {
  return sl_control(nominal, nominal.config(q), qd, e1, e2, rdd, k1, k2, dhat);
}

/// Time derivatives of the learned quantities (eqs. 11, 13, 14).
template <typename T, int N>
struct LearningRates {
  T k1dot, k2dot;
  Vec<T, N> dhatdot;
};

/// Eq. (11) c = e2' + k2d e2 + k1d e1, then (13) k_i' = alpha_i c^T e_i and (14) d_hat' = -alpha_d
/// c.
template <typename T, int N, typename D>
LearningRates<T, N> learning_rates(const Design<D>& d, const Vec<T, N>& e1, const Vec<T, N>& e2,
                                   const Vec<T, N>& e2dot) {
  const Vec<T, N> c = e2dot + d.k2d * e2 + d.k1d * e1;
  return {d.alpha1 * c.dot(e1), d.alpha2 * c.dot(e2), -d.alpha_d * c};
}

}  // namespace sltune::control

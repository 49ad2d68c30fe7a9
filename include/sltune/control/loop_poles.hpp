// The learned loop's poles at given gains, as natural frequencies and damping ratios: of the
// continuous reading's polynomial (bandwidth_polynomial) and of the sampled loop's, with its
// delay (delayed_loop), taken back to the s-plane by s = ln(z) / h.
#pragma once

#include <cmath>
#include <complex>
#include <vector>

#include "sltune/control/sl_controller.hpp"

namespace sltune::control {

/// A pole (of a conjugate pair, the one with Im >= 0): natural frequency |s| / 2 pi [Hz] and
/// damping ratio -Re(s) / |s| (1 for a real stable pole, < 0 unstable).
struct LoopPole {
  double hz = 0, zeta = 0;
  bool pair = false;  ///< stands for a conjugate pair (two poles)
};

/// How many poles of the slowest first `poles` make the loop's own (continuous_poles' count:
/// 3 with d_hat's learning, else 2): the entries up to that many poles, pairs counted twice.
int own_poles(const std::vector<LoopPole>& poles, bool learning);

/// The continuous reading's poles at gains (k1, k2): 3 with d_hat's learning (alpha_d > 0), else
/// 2, each pair once, slowest first.
std::vector<LoopPole> continuous_poles(const Design<double>& d, double k1, double k2);

/// The sampled loop's poles at step h with `delay` samples of delay (delayed_loop at gain 1), as
/// s = ln(z) / h, each pair once, slowest first. Its first own_poles() continue the continuous
/// loop's (as h -> 0, z -> e^(s h)); the rest are the hold's and the delay's, at natural
/// frequencies of the order of the sample rate and above (a root z = 0: infinite).
std::vector<LoopPole> sampled_poles(const Design<double>& d, double k1, double k2, double h,
                                    int delay);

/// The fastest of the sampled loop's own poles (the slowest own_poles() by |ln z|) as a root z of
/// p, with p'(z) for the derivative of a simple root.
struct OwnRoot {
  std::complex<double> z, slope;
};
OwnRoot fastest_own_root(const LoopPolynomial<double>& p, bool learning);

/// The sampled loop's bandwidth margin at gains (k1, k2) against W [rad/s], with `delay` samples
/// of delay: 1 - |s| / W for its fastest own pole s = ln(z) / h (> 0: every own pole slower than
/// W). With S a Jet, its derivative through the root's: dz = -sum_j dp_j z^j / p'(z).
template <typename D, typename S>
S sampled_bandwidth_margin(const D& alpha_d, const D& k1d, const D& k2d, const S& k1, const S& k2,
                           double h, int delay, double W) {
  const bool learning = value_of(alpha_d) != 0;
  const LoopPolynomial<S> P = delayed_loop(alpha_d, k1d, k2d, k1, k2, h, 1.0, delay, learning);
  LoopPolynomial<double> p;
  p.p.fill(0.0);
  p.degree = P.degree;
  for (int j = 0; j <= P.degree; ++j) p.p[j] = value_of(P.p[j]);
  const OwnRoot r = fastest_own_root(p, learning);
  const std::complex<double> s = std::log(r.z) / h;
  const double w = std::abs(s);
  S m(1.0 - w / W);
  if constexpr (requires { m.v; }) {
    // d|s| = Re(conj(s) ds) / |s| with ds = dz / (z h): sum_j Re(k z^j) dp_j
    m.v.setZero();
    if (std::abs(r.slope) > 0 && w > 0) {
      const std::complex<double> k = -std::conj(s) / (w * r.z * h * r.slope);
      std::complex<double> zj = 1;
      for (int j = 0; j <= P.degree; ++j, zj *= r.z) m.v -= (k * zj).real() / W * P.p[j].v;
    }
  }
  return m;
}

}  // namespace sltune::control

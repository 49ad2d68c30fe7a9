// The classical fourth-order Runge-Kutta step, for any state type with + and scalar *.
#pragma once

namespace sltune::sim {

/// One RK4 step of x' = f(s, x) with step h from x, given the first stage k1 = f(t, x) (callers
/// that need f(t, x) anyway, e.g. to record u at the sample, pass it in). `mid` and `end` name
/// the times t + h/2 and t + h as f takes them: the times themselves, or the indices of a
/// precomputed time grid.
template <class F, class X, class S>
X rk4_step(F&& f, const S& mid, const S& end, const X& x, double h, const X& k1) {
  const X k2 = f(mid, X(x + (0.5 * h) * k1));
  const X k3 = f(mid, X(x + (0.5 * h) * k2));
  const X k4 = f(end, X(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

template <class F, class X>
X rk4_step(F&& f, double t, const X& x, double h) {
  return rk4_step(f, t + 0.5 * h, t + h, x, h, X(f(t, x)));
}

}  // namespace sltune::sim

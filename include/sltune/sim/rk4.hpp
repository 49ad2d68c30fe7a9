// The classical fourth-order Runge-Kutta step, for any state type with + and scalar *.
#pragma once

namespace sltune::sim {

/// One RK4 step of x' = f(t, x) from (t, x) with step h, given the first stage k1 = f(t, x)
/// (callers that need f(t, x) anyway, e.g. to record u at the sample, pass it in).
template <class F, class X>
X rk4_step(F&& f, double t, const X& x, double h, const X& k1) {
  const X k2 = f(t + 0.5 * h, X(x + (0.5 * h) * k1));
  const X k3 = f(t + 0.5 * h, X(x + (0.5 * h) * k2));
  const X k4 = f(t + h, X(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

template <class F, class X>
X rk4_step(F&& f, double t, const X& x, double h) {
  return rk4_step(f, t, x, h, X(f(t, x)));
}

}  // namespace sltune::sim

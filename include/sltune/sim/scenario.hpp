// What one simulated case is made of: a reference trajectory per coordinate (constant plus
// sinusoids, with analytic derivatives), an acceleration-level disturbance (constant plus
// rectangular pulses), the initial state and the controller's design parameters.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "sltune/control/sl_controller.hpp"
#include "sltune/scalar.hpp"

namespace sltune::sim {

/// amplitude * sin(omega t + phase), in SI units (rad for angles).
struct Sinusoid {
  double amplitude = 0, omega = 0, phase = 0;
};

/// r(t) = offset + sum of sinusoids, with r' and r'' in closed form.
struct CoordReference {
  double offset = 0;
  std::vector<Sinusoid> terms;

  void eval(double t, double& r, double& rd, double& rdd) const {
    r = offset;
    rd = 0;
    rdd = 0;
    for (const Sinusoid& s : terms) {
      const double ph = s.omega * t + s.phase;
      const double sn = std::sin(ph), cs = std::cos(ph);
      r += s.amplitude * sn;
      rd += s.amplitude * s.omega * cs;
      rdd -= s.amplitude * s.omega * s.omega * sn;
    }
  }
};

/// A disturbance of `magnitude` on one coordinate, active for t0 <= t < t1.
struct Pulse {
  int coord = 0;
  double magnitude = 0, t0 = 0, t1 = 0;
};

/// Acceleration-level disturbance d(t) (eq. 5): constant per coordinate plus pulses.
struct Disturbance {
  std::vector<double> constant;
  std::vector<Pulse> pulses;

  /// Multiplies the constant part and every pulse by `factor`.
  void scale(double factor) {
    for (double& d : constant) d *= factor;
    for (Pulse& p : pulses) p.magnitude *= factor;
  }

  template <int N>
  Vec<double, N> at(double t) const {
    Vec<double, N> d;
    for (int i = 0; i < N; ++i) d(i) = constant[i];
    for (const Pulse& p : pulses)
      if (p.t0 <= t && t < p.t1) d(p.coord) += p.magnitude;
    return d;
  }
};

/// One case: reference, disturbance, initial state and design parameters. Vectors have one
/// entry per plant coordinate.
struct Scenario {
  std::string name;
  std::string description;
  std::vector<CoordReference> reference;
  Disturbance disturbance;
  std::vector<double> q0, qd0, dhat0;
  control::Design<double> design;
};

}  // namespace sltune::sim

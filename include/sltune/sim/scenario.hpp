// What one simulated case is made of: a reference trajectory per coordinate (constant plus
// sinusoids, with analytic derivatives, or a piecewise polynomial through waypoints or samples), an
// acceleration-level disturbance (constant plus rectangular pulses), the initial state and the
// controller's design parameters.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "sltune/control/sl_controller.hpp"
#include "sltune/model/urdf_robot.hpp"
#include "sltune/scalar.hpp"

namespace sltune::sim {

/// amplitude * sin(omega t + phase), in SI units (rad for angles).
struct Sinusoid {
  double amplitude = 0, omega = 0, phase = 0;
};

/// A piecewise polynomial of degree <= 5: on [t[i], t[i+1]) the polynomial c[i] in (t - t[i]);
/// before t[0] its value there, from the last knot on its value, velocity and acceleration
/// there, and after it that value held (velocity and acceleration 0).
struct Path {
  std::vector<double> t;                 ///< knots, strictly increasing (empty: no path)
  std::vector<std::array<double, 6>> c;  ///< one per segment (t.size() - 1)
  std::array<double, 3> end{};           ///< value, velocity, acceleration at the last knot

  /// The quintic on [0, T] with value, velocity and acceleration a at 0 and b at T (the
  /// minimum-jerk segment when both velocities and accelerations are 0).
  static std::array<double, 6> quintic(const std::array<double, 3>& a,
                                       const std::array<double, 3>& b, double T) {
    const double d = b[0] - a[0], T2 = T * T;
    return {a[0],
            a[1],
            0.5 * a[2],
            (20 * d - (8 * b[1] + 12 * a[1]) * T - (3 * a[2] - b[2]) * T2) / (2 * T2 * T),
            (-30 * d + (14 * b[1] + 16 * a[1]) * T + (3 * a[2] - 2 * b[2]) * T2) / (2 * T2 * T2),
            (12 * d - 6 * (b[1] + a[1]) * T - (a[2] - b[2]) * T2) / (2 * T2 * T2 * T)};
  }

  void eval(double x, double& r, double& rd, double& rdd) const {
    if (x >= t.back()) {
      r = end[0];
      rd = x == t.back() ? end[1] : 0.0;
      rdd = x == t.back() ? end[2] : 0.0;
      return;
    }
    const size_t i = x <= t.front() ? 0 : std::upper_bound(t.begin(), t.end(), x) - t.begin() - 1;
    const std::array<double, 6>& k = c[i];
    const double u = std::max(x - t[i], 0.0);
    r = k[0] + u * (k[1] + u * (k[2] + u * (k[3] + u * (k[4] + u * k[5]))));
    rd = k[1] + u * (2 * k[2] + u * (3 * k[3] + u * (4 * k[4] + u * 5 * k[5])));
    rdd = 2 * k[2] + u * (6 * k[3] + u * (12 * k[4] + u * 20 * k[5]));
  }
};

/// Through knots t (strictly increasing) with value y, velocity v and acceleration a at each:
/// a quintic per segment, so r, r' and r'' are continuous and take the given values at the knots.
Path quintic_path(const std::vector<double>& t, const std::vector<double>& y,
                  const std::vector<double>& v, const std::vector<double>& a);
/// The not-a-knot cubic spline through (t, y) (C^2; a parabola through 3 points, a line
/// through 2), for samples that give positions only.
Path spline_path(const std::vector<double>& t, const std::vector<double>& y);

/// r(t) = offset + sum of sinusoids (r' and r'' in closed form) + a path (waypoints or a
/// recorded trajectory), when it has one.
struct CoordReference {
  double offset = 0;
  std::vector<Sinusoid> terms;
  Path path;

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
    if (path.t.empty()) return;
    double p, pd, pdd;
    path.eval(t, p, pd, pdd);
    r += p;
    rd += pd;
    rdd += pdd;
  }
};

/// A disturbance of `magnitude` on one coordinate, active for t0 <= t < t1.
struct Pulse {
  int coord = 0;
  double magnitude = 0, t0 = 0, t1 = 0;
  /// `magnitude` is a generalised force on the coordinate [N m, or N on a prismatic joint]
  /// through the true plant's M(q)^-1 at each stage, not an acceleration (the paper's d).
  bool torque = false;
};

/// A wrench on a link of a URDF plant over [t0, t1): a force [N] and a moment [N m] at the
/// link's origin, in its axes or (`world`) the world's; the joints feel J(q)^T of it, through
/// the true plant's M(q)^-1 at each stage.
struct LinkPush {
  std::string link;
  model::UrdfLinkFrame frame;
  bool world = false;
  Vec<double, 3> force = Vec<double, 3>::Zero(), moment = Vec<double, 3>::Zero();
  double t0 = 0, t1 = 0;
};

/// u plus the generalised forces at t of the torque pulses (magnitude(j): pulse j's) and the
/// link pushes (force(j), moment(j): push j's) on `plant` at configuration k; u itself without.
template <class Plant, typename T, int N, class Magnitude, class Force, class Moment>
Vec<T, N> add_pushes(const Plant& plant, const typename Plant::template Config<T>& k,
                     const Vec<T, N>& u, double t, const std::vector<Pulse>& pulses,
                     const std::vector<LinkPush>& pushes, Magnitude&& magnitude, Force&& force,
                     Moment&& moment) {
  Vec<T, N> out = u;
  for (size_t j = 0; j < pulses.size(); ++j)
    if (pulses[j].torque && pulses[j].t0 <= t && t < pulses[j].t1)
      out(pulses[j].coord) += magnitude(j);
  if constexpr (requires { plant.model->frames; })
    for (size_t j = 0; j < pushes.size(); ++j)
      if (pushes[j].t0 <= t && t < pushes[j].t1)
        out += plant.wrench_torques(k, pushes[j].frame, pushes[j].world, force(j), moment(j));
  return out;
}

/// The disturbance: at the acceleration level d(t) (eq. 5), constant per coordinate plus
/// pulses; and pushes, torque pulses and wrenches on links, through the plant's M(q)^-1.
struct Disturbance {
  std::vector<double> constant;
  std::vector<Pulse> pulses;
  std::vector<LinkPush> pushes;

  /// Multiplies the constant part, every pulse and every push by `factor`.
  void scale(double factor) {
    for (double& d : constant) d *= factor;
    for (Pulse& p : pulses) p.magnitude *= factor;
    for (LinkPush& w : pushes) {
      w.force *= factor;
      w.moment *= factor;
    }
  }

  /// Some push (a torque pulse or a wrench on a link).
  bool pushing() const {
    return !pushes.empty() ||
           std::any_of(pulses.begin(), pulses.end(), [](const Pulse& p) { return p.torque; });
  }

  /// The acceleration-level part d(t).
  template <int N>
  Vec<double, N> at(double t) const {
    Vec<double, N> d;
    for (int i = 0; i < N; ++i) d(i) = constant[i];
    for (const Pulse& p : pulses)
      if (!p.torque && p.t0 <= t && t < p.t1) d(p.coord) += p.magnitude;
    return d;
  }

  /// The torque u plus the pushes' at t on `plant` at configuration k (add_pushes).
  template <class Plant, typename T, int N>
  Vec<T, N> pushed(const Plant& plant, const typename Plant::template Config<T>& k,
                   const Vec<T, N>& u, double t) const {
    if (!pushing()) return u;
    return add_pushes<Plant, T, N>(
        plant, k, u, t, pulses, pushes, [&](size_t j) { return T(pulses[j].magnitude); },
        [&](size_t j) { return pushes[j].force; }, [&](size_t j) { return pushes[j].moment; });
  }
};

/// When the hand holds the part of a plant with one (plant.grasp): from `from` until `to`.
struct Grasp {
  double from = INFINITY, to = INFINITY;
  bool active() const { return std::isfinite(from); }
  bool holds(double t) const { return from <= t && t < to; }
};

/// `truth` with the part in its hand: a URDF plant of a problem with plant.grasp (a copy with
/// UrdfRobotT::holding), else truth itself.
template <class Plant>
Plant holding_part(const Plant& truth) {
  if constexpr (requires { truth.holding_part(); })
    return truth.holding_part();
  else
    return truth;
}

/// The true plant at time t: with its part in the hand over a case's grasp window.
template <class Plant>
class HandPlant {
 public:
  HandPlant(const Plant& truth, const Grasp& grasp) : truth_(truth), grasp_(grasp) {
    if constexpr (kCanHold)
      if (grasp.active()) held_ = truth.holding_part();
  }
  const Plant& at(double t) const {
    if constexpr (kCanHold) return held_ && grasp_.holds(t) ? *held_ : truth_;
    return truth_;  // the closed-form plants: known at compile time, in their flattened loop
  }

 private:
  static constexpr bool kCanHold = requires(const Plant& p) { p.holding_part(); };
  const Plant& truth_;
  Grasp grasp_;
  std::optional<Plant> held_;
};

/// One case: reference, disturbance, initial state and design parameters. Vectors have one
/// entry per plant coordinate.
struct Scenario {
  std::string name;
  std::string description;
  std::vector<CoordReference> reference;
  Disturbance disturbance;
  Grasp grasp;  ///< the true plant holds its part over this window (the controller's model never)
  std::vector<double> q0, qd0, dhat0;
  control::Design<double> design;
};

}  // namespace sltune::sim

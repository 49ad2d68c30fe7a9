// Lane-wise operations on the scalar of a templated loop: a plain scalar (double, ceres::Jet) is
// one lane; a SIMD batch of plants (src/sim/simd.hpp specialises Lanes for it) is several.
#pragma once

#include <cmath>

#include "sltune/scalar.hpp"

namespace sltune::sim {

/// Lane-wise operations on a scalar type. A plain scalar (double, ceres::Jet) is one lane with a
/// bool mask; comparisons of Jets compare values.
template <typename T>
struct Lanes {
  using Mask = bool;
  using Scalar = T;  ///< the value of one lane
  static constexpr int kWidth = 1;
  static T select(Mask m, const T& a, const T& b) { return m ? a : b; }
  static T max(const T& a, const T& b) { return a < b ? b : a; }  // as std::max
  static T min(const T& a, const T& b) { return b < a ? b : a; }  // as std::min
  static T abs(const T& a) {
    using std::abs;
    return abs(a);
  }
  static Mask greater(const T& a, const T& b) { return a > b; }
  static Mask both(Mask a, Mask b) { return a && b; }
  static Mask either(Mask a, Mask b) { return a || b; }
  static Mask but_not(Mask a, Mask b) { return a && !b; }
  static bool any(Mask m) { return m; }
  static bool all(Mask m) { return m; }
  static bool lane(Mask m, int) { return m; }
  /// Finite, and (when `bounded`) |x| <= bound.
  static Mask ok(const T& x, bool bounded, double bound) {
    const double v = value_of(x);
    return std::isfinite(v) && (!bounded || std::abs(v) <= bound);
  }
  static Scalar get(const T& x, int) { return x; }
  static T from(const double* v) { return T(v[0]); }  ///< lane l = v[l] (a constant Jet)
};

}  // namespace sltune::sim

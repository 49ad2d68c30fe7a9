// The search space of a tuning run: per SL design parameter either a fixed value or bounds,
// searched in log space for positive parameters. x is the vector of free parameters.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sltune/control/sl_controller.hpp"

namespace sltune::tune {

struct ParamSpace {
  bool fixed = false;
  double value = 0;       ///< when fixed
  double lo = 0, hi = 0;  ///< natural units (ignored when fixed)
  bool log = true;        ///< search log(value); needs lo > 0
};

struct DesignSpace {
  static constexpr int kSize = control::Design<double>::kSize;
  std::array<ParamSpace, kSize> p{};
  control::Design<double> start;  ///< start point (fixed parameters hold their value)
  bool start_given = false;       ///< false: start from each case's own gains

  /// `d` with the fixed parameters set to their values and the free ones clamped to bounds.
  control::Design<double> project(control::Design<double> d) const;

  /// Indices (into Design) of the free parameters.
  std::vector<int> free() const;
  std::vector<double> to_x(const control::Design<double>& d) const;
  control::Design<double> from_x(const double* x) const;
  std::vector<double> lower() const;  ///< bounds in x space
  std::vector<double> upper() const;
  /// d design[free[j]] / d x[j].
  double dvalue_dx(int j, const control::Design<double>& d) const;
  /// Whether d lies inside the bounds (with relative slack).
  bool contains(const control::Design<double>& d) const;
  /// The largest condition (21) margin at (k1_0, k2_0) any design in the box can have.
  double max_condition21_margin() const;
};

}  // namespace sltune::tune

// Reading an SL design (k1d ... k2_0) from a YAML mapping; shared by problem and gain files.
#pragma once

#include "sltune/control/sl_controller.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "sltune/tune/design_space.hpp"

namespace sltune::io::detail {

/// The value of design parameter k at `v`: a learning rate may be 0 (no adaptation), a gain
/// must be positive (paper, Section 3).
inline double read_design_value(const YamlNode& v, int k) {
  return tune::DesignSpace::is_rate(k) ? v.non_negative() : v.positive();
}

/// Reads the seven design parameters from `n` (other keys are the caller's to check).
inline control::Design<double> read_design(const YamlNode& n) {
  using D = control::Design<double>;
  D d;
  for (int i = 0; i < D::kSize; ++i)
    d[i] = read_design_value(n.at(std::string(D::kNames[i]), "a number"), i);
  return d;
}

inline std::vector<std::string> design_names() {
  using D = control::Design<double>;
  return {D::kNames.begin(), D::kNames.end()};
}

}  // namespace sltune::io::detail

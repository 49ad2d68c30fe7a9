// Reading an SL design (k1d ... k2_0) from a YAML mapping; shared by problem and gain files.
#pragma once

#include "sltune/control/sl_controller.hpp"
#include "sltune/io/yaml_reader.hpp"

namespace sltune::io::detail {

/// Reads the seven design parameters from `n` (other keys are the caller's to check). Learning
/// rates may be 0 (no adaptation); gains must be positive (paper, Section 3).
inline control::Design<double> read_design(const YamlNode& n) {
  using D = control::Design<double>;
  D d;
  for (int i = 0; i < D::kSize; ++i) {
    const std::string name(D::kNames[i]);
    const YamlNode v = n.at(name, "a number");
    d[i] = name.rfind("alpha", 0) == 0 ? v.non_negative() : v.positive();
  }
  return d;
}

inline std::vector<std::string> design_names() {
  using D = control::Design<double>;
  return {D::kNames.begin(), D::kNames.end()};
}

}  // namespace sltune::io::detail

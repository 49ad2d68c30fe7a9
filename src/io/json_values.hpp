// Internal: how the JSON writers of io write a number (null when not finite) and an SL design.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sltune/control/sl_controller.hpp"

namespace sltune::io::detail {

/// `x` as JSON, null when it is not finite (JSON has no NaN or infinity).
inline nlohmann::ordered_json json_number(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

/// {names[i]: v[i]} for every coordinate i (null where v[i] is not finite).
template <class Values>
nlohmann::ordered_json per_coordinate(const std::vector<std::string>& names, const Values& v) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (size_t i = 0; i < names.size(); ++i) j[names[i]] = json_number(v[i]);
  return j;
}

/// {k1d: ..., ..., k2_0: ...}.
inline nlohmann::ordered_json design_json(const control::Design<double>& d) {
  nlohmann::ordered_json j;
  for (int k = 0; k < control::Design<double>::kSize; ++k)
    j[std::string(control::Design<double>::kNames[k])] = d[k];
  return j;
}

}  // namespace sltune::io::detail

// Internal: what the two readers of a problem file share — problem_file.cpp reads the
// simulation sections, tune_file.cpp the tuning sections; both check plant parameters alike.
#pragma once

#include <string>

#include "sltune/io/outputs.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "sltune/model/plant.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::io::detail {

/// The simulation part of the problem file `root` (every top-level key is checked here).
sim::Problem read_problem(const YamlNode& root);

/// What a value of `spec` must be ("a positive value", "a value >= 0"), or "" when `x` is one.
inline std::string outside_domain(const model::ParamSpec& spec, double x) {
  if (spec.domain == model::Domain::kPositive && !(x > 0)) return "a positive value";
  if (spec.domain == model::Domain::kNonNegative && !(x >= 0)) return "a value >= 0";
  return "";
}

/// Refuses, at `where`, a plant whose inertia matrix M(q) is not positive definite: "`subject`
/// an inertia matrix ... expected `expected` M(q) > 0 in every configuration".
template <class Plant>
void check_inertia(const Plant& plant, const YamlNode& where, const std::string& subject,
                   const std::string& expected) {
  const double lowest = model::min_inertia_eigenvalue(plant);
  if (!(lowest > 1e-12))
    where.fail(subject +
               " an inertia matrix M(q) that is not positive definite (smallest "
               "eigenvalue " +
               format_number(lowest) + "); expected " + expected +
               " M(q) > 0 in every configuration");
}

}  // namespace sltune::io::detail

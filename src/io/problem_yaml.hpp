// Internal: what the two readers of a problem file share — problem_file.cpp reads the
// simulation sections, tune_file.cpp the tuning sections; both check plant parameters alike.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "sltune/io/outputs.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "sltune/model/plant.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::io::detail {

/// Every fixed key of a problem file, by the mapping it belongs to: the readers accept these and
/// no others (the names of coordinates, cases, plant parameters, design parameters and the
/// optimizer's options come from the problem and their own lists). docs/problem-files.md names
/// every one (ProblemKeys.EveryKeyIsDocumented).
inline const std::map<std::string, std::vector<std::string>>& problem_keys() {
  static const std::map<std::string, std::vector<std::string>> keys{
      {"",
       {"name", "description", "plant", "simulation", "disturbance", "initial", "cases",
        "uncertainty", "objective", "constraints", "design", "optimizer", "timing", "sensing",
        "drive"}},
      {"plant", {"model", "true", "nominal"}},
      {"plant (urdf)",
       {"model", "file", "gravity", "payload", "grasp", "coulomb_velocity", "elastic", "true",
        "nominal"}},
      {"plant.elastic", {"stiffness", "transmission_damping"}},
      {"timing", {"delay"}},
      {"sensing", {"position", "velocity", "seed"}},
      {"sensing.position", {"resolution", "noise"}},
      {"sensing.velocity", {"from", "noise", "cutoff"}},
      {"drive", {"lag", "rate_limit", "saturation"}},
      {"plant.payload", {"link", "mass", "com"}},
      {"plant.grasp", {"link", "mass", "com"}},
      {"cases.grasp", {"from", "to"}},
      {"simulation", {"step", "horizon", "mode", "settling_time", "divergence_bound", "substeps"}},
      {"disturbance", {"constant", "pulses", "pushes"}},
      {"disturbance.pulses", {"coord", "magnitude", "torque", "from", "to"}},
      {"disturbance.pushes", {"link", "force", "moment", "frame", "from", "to"}},
      {"initial", {"q", "qdot"}},
      {"cases",
       {"name", "description", "reference", "disturbance", "initial", "gains", "dhat_0", "grasp"}},
      {"reference (a coordinate's)", {"unit", "constant", "sin", "cos"}},
      {"reference sin and cos terms", {"amplitude", "omega", "phase"}},
      {"reference (a task's)", {"waypoints", "file"}},
      {"reference.waypoints", {"t", "q", "qdot", "qddot"}},
      {"uncertainty",
       {"parameters", "disturbance_scale", "include", "training", "validation", "holdout",
        "adversarial"}},
      {"uncertainty.parameters (a relative range)", {"relative"}},
      {"uncertainty.parameters (an absolute range)", {"min", "max"}},
      {"uncertainty.disturbance_scale", {"min", "max"}},
      {"uncertainty sample sets", {"method", "count", "seed", "role"}},
      {"uncertainty.adversarial", {"rounds", "plants", "points", "iterations"}},
      {"objective",
       {"modes", "error_weights", "effort_weights", "case_weights", "aggregate",
        "divergence_penalty", "normalise", "combine"}},
      {"constraints",
       {"condition21_margin", "condition21_along_run", "peak_u", "peak_u_relative",
        "peak_u_relative_to", "peak_u_unseen", "worst_cost_relative", "settled_rms_relative",
        "settled_rms_unseen", "no_divergence", "joint_limits", "velocity_limits",
        "sampled_gain_margin", "certificate_divergence", "bandwidth"}},
      {"constraints.peak_u (of the URDF)", {"urdf"}},
      {"constraints.bandwidth", {"max_hz"}},
      {"design (a parameter's box)", {"min", "max", "scale"}},
      {"design (a fixed parameter)", {"fixed"}},
  };
  return keys;
}
/// The keys of the mapping `where` (a name of problem_keys()).
inline const std::vector<std::string>& keys(const std::string& where) {
  return problem_keys().at(where);
}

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

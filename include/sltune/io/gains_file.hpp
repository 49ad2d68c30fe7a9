// Gain files: a ROS 2 parameters file (`node: ros__parameters: {...}`) holding one SL design for
// every case and/or per-case designs, plus metadata under `sltune.*`.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sltune/control/sl_controller.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::io {

struct GainSet {
  std::string node = "sl_controller";                   ///< the ROS 2 node name
  std::optional<control::Design<double>> all;           ///< used by every case without its own
  std::map<std::string, control::Design<double>> per_case;
  std::map<std::string, std::string> metadata;          ///< written under sltune.* (text values)

  /// The design for `case_name`: its own, else `all`; nullptr when neither exists.
  const control::Design<double>* for_case(const std::string& case_name) const;
};

/// Reads a gain file and checks it against `problem` (known cases, every case covered).
GainSet load_gains(const std::string& path, const sim::Problem& problem);
/// Reads a gain file without a problem to check it against: per-case designs as they are named.
GainSet load_gains(const std::string& path);
/// Writes `gains` atomically (temporary file, then rename). Numbers keep full precision and
/// always have a decimal point so that ROS 2 reads them as doubles; every text (case names,
/// metadata) is a double-quoted YAML string, whatever characters it holds. ConfigError
/// naming `path` when gains.node is not a ROS 2 node name.
void write_gains(const std::string& path, const GainSet& gains);

/// Refuses (ConfigError blaming `where`, e.g. "--node-name") a name ROS 2 does not take for a
/// node: empty, longer than 255, a character other than a letter, digit or underscore, or a
/// digit first.
void check_node_name(const std::string& name, const std::string& where);

/// The gain file of a tuning result, with its metadata (problem, description, optimiser,
/// objective, condition (21) margin, seed, feasibility) and the controller's (sample time,
/// modes, the URDF and the nominal model's overrides: io::deployment_metadata).
GainSet gains_from_result(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                          const tune::TuneResult& result);

/// Replaces each case's design in `problem` with the one from `gains`.
void apply_gains(sim::Problem& problem, const GainSet& gains);

}  // namespace sltune::io

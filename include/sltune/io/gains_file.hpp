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
/// Writes `gains` atomically (temporary file, then rename). Numbers keep full precision and
/// always have a decimal point so that ROS 2 reads them as doubles; every text (case names,
/// metadata) is a double-quoted YAML string, whatever characters it holds.
void write_gains(const std::string& path, const GainSet& gains);

/// The gain file of a tuning result, with its metadata (problem, description, optimiser,
/// objective, condition (21) margin, seed, feasibility).
GainSet gains_from_result(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                          const tune::TuneResult& result);

/// Replaces each case's design in `problem` with the one from `gains`.
void apply_gains(sim::Problem& problem, const GainSet& gains);

}  // namespace sltune::io

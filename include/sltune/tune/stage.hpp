// An optimiser stage of a tuning pipeline ("nlopt:LN_COBYLA", "ceres") read once: the back-end
// that runs it and the kind of search it is, which the option rules and the tuner go by.
#pragma once

#include <optional>
#include <string>

namespace sltune::tune {

/// One stage as TuneOptions::stages names it: a back-end's name ("ceres") or name and algorithm
/// ("nlopt:LN_COBYLA").
struct Stage {
  std::string text;            ///< as written
  std::string backend;         ///< the back-end that runs it: "ceres", "nlopt"
  std::string algorithm;       ///< the back-end's algorithm ("LN_COBYLA"), "" for a back-end of one
  bool global = false;         ///< samples the whole box and ends where its budget runs out
  bool uses_gradient = false;  ///< follows the gradient (a diverging rollout has none)
  /// Builds smooth conservative models of every constraint (NLopt's MMA and CCSAQ), which a peak
  /// |u|, a maximum over the run, is not.
  bool smooth_constraint_models = false;

  /// Searches near its start point (multistart, goes on while it reduces a violation).
  bool local() const { return !global; }

  /// The stage `text` names, or nullopt when no back-end runs it; then `*error`, when given,
  /// says why in one line: "unknown optimiser 'X'; expected ceres or nlopt:NAME with NAME one of
  /// ...", or why the back-end cannot run an algorithm it knows.
  static std::optional<Stage> parse(const std::string& text, std::string* error = nullptr);
};

}  // namespace sltune::tune

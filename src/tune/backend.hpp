// Internal: the optimiser back-ends, one row each in kBackends. A back-end is one file
// (src/tune/NAME_backend.cpp) that defines its row; Stage::parse and the tuner read the rows.
#pragma once

#include <string>
#include <vector>

#include "search.hpp"
#include "sltune/tune/stage.hpp"

namespace sltune::tune::detail {

struct Backend {
  /// A stage is the name alone, or the name, ':' and an algorithm.
  const char* name;
  /// How stages name it, for the list of what a stage may be ("nlopt:NAME with NAME one of ...").
  std::string (*syntax)();
  /// Whether it has `algorithm` ("" for a stage that is the name alone).
  bool (*knows)(const std::string& algorithm);
  /// Sets the kind of search of `stage` (an algorithm it knows); returns why it cannot run it,
  /// or "".
  std::string (*classify)(Stage& stage);
  /// Why it cannot optimise `spec`, or ""; nullptr when it optimises any.
  std::string (*spec_error)(const eval::EvalSpec& spec);
  /// One optimisation from x0 with at most `budget` evaluations (Ceres: iterations); returns how
  /// it ended.
  std::string (*run)(Search& search, const Stage& stage, const std::vector<double>& x0, int budget);
};

extern const Backend kCeresBackend, kNloptBackend;
/// In the order the list of what a stage may be names them.
inline constexpr const Backend* kBackends[] = {&kCeresBackend, &kNloptBackend};

/// The row of the back-end that runs `stage`.
const Backend& backend(const Stage& stage);

/// Whether `name` (e.g. "LN_COBYLA") is an NLopt algorithm.
bool nlopt_known(const std::string& name);
/// The NLopt algorithms the NLopt back-end runs, in NLopt's order: not AUGLAG or MLSL (they need
/// a sub-optimiser of their own), LN_NEWUOA and LN_NEWUOA_BOUND (they leave the bounds),
/// GD_STOGO* and GN_AGS (not in the NLopt library linked) or LD_LBFGS_NOCEDAL (not implemented
/// by NLopt).
const std::vector<std::string>& nlopt_supported();


}  // namespace sltune::tune::detail

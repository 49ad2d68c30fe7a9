// Problem files (problems/*.yaml): the plant and its nominal model, the time grid and the cases
// (the tuning sections: tune_file.hpp). The format is described in docs/problem-files.md;
// every mistake is reported as FILE:LINE:COL.
#pragma once

#include <string>
#include <vector>

#include "sltune/sim/problem.hpp"

namespace sltune::io {

/// Loads and validates a problem file (all of it), keeping the simulation part.
sim::Problem load_problem(const std::string& path);
/// Same, from text; `name` stands for the file name in messages.
sim::Problem load_problem_text(const std::string& text, const std::string& name);

/// The cases called `names` (all cases when `names` is empty). An unknown or repeated name is a
/// ConfigError that blames `where`, the place the names come from (e.g. "--case"; by default
/// the problem file).
std::vector<const sim::Scenario*> select_cases(const sim::Problem& problem,
                                               const std::vector<std::string>& names,
                                               const std::string& where = "");

}  // namespace sltune::io

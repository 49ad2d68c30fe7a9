// The tuning sections of a problem file (uncertainty, objective, constraints, design,
// optimizer; each optional), loaded with the simulation part into a tune::TuneProblem.
// The format is described in docs/problem-files.md; every mistake is reported as FILE:LINE:COL.
#pragma once

#include <string>

#include "sltune/tune/tuner.hpp"

namespace sltune::io {

/// Loads and validates a problem file with its tuning sections. Throws ConfigError on any
/// mistake.
tune::TuneProblem load_tune_problem(const std::string& path);
/// Same, from text; `name` stands for the file name in messages.
tune::TuneProblem load_tune_problem_text(const std::string& text, const std::string& name);

}  // namespace sltune::io

// The report of a comparison of gain sets: compare.json (for tools) and compare.md (for
// people), each with the verdict of every set against the last one and the metric tables.
#pragma once

#include <string>
#include <vector>

#include "sltune/eval/compare.hpp"

namespace sltune::io {

/// compare.json: per plant set the gains, their condition (21) margins, the dominance verdicts
/// and per (case, mode) every set's metrics.
std::string comparison_json(const std::vector<eval::Comparison>& comparisons);
/// compare.md: the same as Markdown tables.
std::string comparison_markdown(const std::vector<eval::Comparison>& comparisons);
/// What `sltune compare` prints without --tables: per plant set, one line for every set against
/// the last (the largest ratios over the cases and modes, and its diverged plants).
std::string comparison_summary(const std::vector<eval::Comparison>& comparisons);

}  // namespace sltune::io

// Reports of tuning runs and comparisons, as JSON (for tools) and Markdown (for people).
#pragma once

#include <string>

#include "sltune/eval/compare.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::io {

/// The gain file of a tuning result, with its metadata (problem, optimiser, objective,
/// condition (21) margin, seed).
GainSet gains_from_result(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                          const tune::TuneResult& result);

std::string tune_report_json(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                             const tune::TuneResult& result);
std::string tune_report_markdown(const tune::TuneProblem& problem,
                                 const tune::TuneOptions& options, const tune::TuneResult& result);

/// Condition (21) margin at (k1_0, k2_0) on an n x n log grid of (alpha_d, k1d) over the
/// design bounds, the other parameters at `at`: CSV alpha_d,k1d,margin.
std::string condition21_slice_csv(const tune::TuneProblem& problem,
                                  const control::Design<double>& at, int n = 81);

std::string comparison_json(const std::vector<eval::Comparison>& comparisons);
std::string comparison_markdown(const std::vector<eval::Comparison>& comparisons);

}  // namespace sltune::io

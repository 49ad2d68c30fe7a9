// The report of a tuning run: report.json (for tools), report.md (for people) and the
// condition (21) slice through the tuned design as CSV.
#pragma once

#include <string>

#include "sltune/tune/design_space.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::io {

/// report.json: the problem, the options, per design its gains, objective, constraints and the
/// optimiser's history.
std::string tune_report_json(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                             const tune::TuneResult& result);
/// report.md: the same for people, with the tuned gains beside the problem's own.
std::string tune_report_markdown(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                                 const tune::TuneResult& result);

/// condition21_slice.csv: one row alpha_d,k1d,margin per grid point, alpha_d-major.
std::string condition21_slice_csv(const tune::Condition21Slice& slice);

}  // namespace sltune::io

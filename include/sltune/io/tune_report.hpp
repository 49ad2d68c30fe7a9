// The report of a tuning run: report.json (for tools), report.md (for people) and the
// condition (21) slice through the tuned design as CSV.
#pragma once

#include <string>

#include "sltune/eval/compare.hpp"
#include "sltune/tune/design_space.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::io {

/// The verdict in one line: adopt or not, the ranges of the ratios, divergences, then every
/// criterion on which the tuned gains are worse than the problem's own (eval::worse_line).
/// A real loop's effects in words ("1-sample delay, encoders of 1.2e-05, ..."; "the ideal loop").
std::string loop_text(const sim::RealLoop& loop);
std::string verdict_line(const eval::Verdict& v);

/// The tuned parameters on a bound of the design box (tune::at_bounds) for people, one line:
/// "at a bound of design: k1d = 100 (upper; widen design.k1d.max), ..." (each prefixed by its
/// case when tuned per case); "" when none is. With constraints.bandwidth, an upper bound is
/// never to be widened past what the bandwidth allows: the line says where that is, or that the
/// loop is at its bandwidth already.
std::string at_bounds_line(const tune::TuneProblem& problem, const tune::TuneResult& result);

/// report.json: the problem, the options, the verdict, the parameters on a bound of the design
/// box (at_bounds), per design its gains, objective, constraints, training and held-out peak
/// ratios and the optimiser's history.
std::string tune_report_json(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                             const tune::TuneResult& result, const eval::Verdict& verdict);
/// report.md: the same for people: the verdict first (per case and mode the ratios against the
/// problem's own gains on validation and the true plant, the peak ratio on training, held-out
/// and validation plants side by side), then the tuned gains beside the problem's own.
std::string tune_report_markdown(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                                 const tune::TuneResult& result, const eval::Verdict& verdict);
/// front.json: what the budgets are (`of`), per budget its gains and the verdict summaries
/// (eval::summarise) on validation and the true plant, and the problem's own gains as the point
/// they are measured against.
std::string front_json(const tune::TuneProblem& problem, tune::FrontOf of,
                       const std::vector<tune::FrontPoint>& front,
                       const std::vector<eval::Verdict>& verdicts);

/// condition21_slice.csv: one row alpha_d,k1d,margin per grid point, alpha_d-major.
std::string condition21_slice_csv(const tune::Condition21Slice& slice);

}  // namespace sltune::io

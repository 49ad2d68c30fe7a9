// Result files: per-case trace CSV and the simulation summary JSON. Every file is written to a
// temporary name and renamed, so a reader never sees half a file.
#pragma once

#include <string>
#include <vector>

#include "sltune/sim/problem.hpp"

namespace sltune::io {

/// Writes `content` to `path` through a temporary file in the same folder, fsync and a rename,
/// then syncs the folder: a reader sees the old file or the new one, never half of one, and so
/// does whoever reads it after a power cut. Throws IoError (nothing left behind) if any step fails.
void write_file_atomic(const std::string& path, const std::string& content);

/// Creates `dir` (and its parents) and proves it writable by writing and removing a probe file,
/// so a run fails before its first rollout, not after hours of work. Throws IoError.
void make_output_dir(const std::string& dir);

/// Shortest text that reads back to exactly `x` ("null" for a non-finite value).
std::string format_number(double x);

/// CSV with a header row of `columns` and the trace's used rows.
std::string trace_csv(const std::vector<std::string>& columns, const sim::Trace& trace);

/// One simulated case for the summary.
struct CaseRun {
  const sim::Scenario* scenario;
  sim::Mode mode;
  sim::RolloutResult<double> result;
};

/// summary.json: per case ISE, RMS and max |e| per coordinate (whole run and after settling),
/// final error, peak |u|, final k1, k2, d-hat, condition (21) margin, divergence.
std::string summary_json(const sim::Problem& problem, const std::vector<CaseRun>& runs);

}  // namespace sltune::io

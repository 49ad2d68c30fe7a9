// compare and verify as a program runs them: the gain sets labelled, the comparison (with the
// adoption verdict of the first set) or the verification, and their files. The CLI's `compare`
// and `verify` and Python's sltune.compare and sltune.verify are their arguments plus these.
#pragma once

#include <string>
#include <vector>

#include "sltune/eval/compare.hpp"
#include "sltune/eval/verify.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::app {

/// `sets` as given, then with `paper` the problem's own gains (eval::problem_gains); a label
/// met before gets " (N)", N its place in the list, so that every table names each set once.
std::vector<eval::LabelledGains> gain_sets(std::vector<eval::LabelledGains> sets,
                                           const sim::Problem& problem, bool paper);

struct CompareRun {
  std::vector<eval::Comparison> comparisons;
  eval::Adoption adoption;  ///< the first set against the last, by the problem's constraints
  std::string markdown;     ///< compare.md: the tables, then the adoption verdict
  std::string summary;      ///< a line per set and plant set, then the adoption verdict
  std::string json;         ///< compare.json
};
/// `sets` (two or more; the last is the reference) on the validation plants and the true plant.
/// With `out`, compare.md and compare.json are written there; a folder that holds another
/// comparison is refused (ConfigError) unless `overwrite`. Over MPI every rank calls it: the
/// rollouts are shared, rank 0 alone writes.
CompareRun run_compare(const tune::TuneProblem& problem,
                       const std::vector<eval::LabelledGains>& sets, int threads,
                       const std::string& out = "", bool overwrite = false);

struct VerifyRun {
  eval::Verification verification;
  std::string markdown;  ///< verify.md
  std::string summary;   ///< a line per set: diverging plants found, the certificate
  std::string json;      ///< verify.json
};
/// eval::verify of `sets` (the last is the reference); with `out`, verify.md and verify.json
/// are written there, refused over another verification's unless `overwrite`.
VerifyRun run_verify(const tune::TuneProblem& problem, const std::vector<eval::LabelledGains>& sets,
                     const eval::VerifyOptions& options, const std::string& out = "",
                     bool overwrite = false);

/// Unless `overwrite`, a ConfigError naming `dir` when it holds any of `files`: another run's
/// `what` ("a comparison"), which the new run would replace.
void refuse_to_replace(const std::string& dir, const std::vector<std::string>& files,
                       const std::string& what, bool overwrite);

}  // namespace sltune::app

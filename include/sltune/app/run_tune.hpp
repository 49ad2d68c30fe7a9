// A tuning run as a program runs it: the output folder made and proved writable, the folder
// lock, the journal written (or replayed to resume), progress, a stop request, the budget front,
// the verdict and every output file. The CLI's `tune` is its argument parsing plus run_tune, and
// so is Python's sltune.tune; a run without a folder is the same run with no files.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "sltune/eval/compare.hpp"
#include "sltune/eval/verify.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::app {

struct RunOptions {
  /// The output folder (made if missing); empty: no folder, no journal, no file written.
  std::string out{};
  /// Continue the tune recorded in out/journal.jsonl (same problem file and options).
  bool resume = false;
  /// Replace another run's files in `out`: without it (or `resume`), a folder holding a tune's
  /// journal or gains, or a front's front.json, is refused, so a repeated command loses nothing.
  bool overwrite = false;
  /// Budgets: one tune each (tune::tune_front) into out/front/<B>/ and out/front.json instead
  /// of one tune into `out`; a front keeps no journal.
  std::vector<double> front{};
  /// What the budgets are: peak budgets (constraints.peak_u_relative) or settled-RMS
  /// allowances (constraints.settled_rms_relative).
  tune::FrontOf front_of = tune::FrontOf::peak;
  /// With `front`: the folder of a finished tune of the same problem and options, whose result
  /// is the front's point at the problem's own budget (its journal replayed, not tuned again).
  std::string front_from{};
  tune::ProgressFn progress{};  ///< after every evaluation (on rank 0 only)
  eval::StepFn steps{};         ///< as each step of the verdict starts (on rank 0 only)
  /// Set (by a signal, a GUI, another thread) to stop before the next evaluation: the best gains
  /// so far are written and the reports marked interrupted.
  const std::atomic<bool>* stop = nullptr;
  /// The verdict also runs the uncertainty box and the gains' neighbourhood (app::verdict);
  /// false: the validation plants alone, for a quick look (the verdict line says so).
  bool box = true;
  /// The ROS 2 node the gain files are for (their top key; io::check_node_name).
  std::string node_name = "sl_controller";
};

/// One tuned gain set and where its files went.
struct TunedSet {
  double budget = 0;          ///< the front's budget; 0 for a single tune
  std::string dir;            ///< gains.yaml, report.json, report.md, condition21_slice.csv
  tune::TuneProblem problem;  ///< the problem at this set's budget (tune::at_budget)
  tune::TuneResult result;
  eval::Verdict verdict;  ///< against the problem's own gains, on validation and the true plant
};

struct TuneRun {
  std::string out;             ///< RunOptions::out
  bool front = false;          ///< a front (out/front.json) rather than a single tune
  std::vector<TunedSet> sets;  ///< one, or one per budget of the front
  bool interrupted = false;
  /// What the CLI prints: per set the verdict line, the result's brief, the tuned gains, the
  /// parameters on a bound of the design box (io::at_bounds_line) and the files written.
  std::string summary() const;
};

/// Tunes `problem` with `options` as RunOptions say and writes every output. The problem file
/// (problem.sim.source) is fingerprinted into the journal, so a resume of another file or other
/// result-changing options is refused. Throws ConfigError (bad options, a resume with nothing or
/// something else to resume, a folder another tune holds or whose files it would replace) and
/// IoError (an output that cannot be written) before the first rollout where it can. Over MPI
/// every rank calls it: the ranks share the rollouts, rank 0 alone writes, and an error on one
/// is thrown on all.
TuneRun run_tune(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                 const RunOptions& run);

}  // namespace sltune::app

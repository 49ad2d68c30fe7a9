// A tuning run as a program runs it: the output folder made and proved writable, the folder
// lock, the journal written (or replayed to resume), progress, a stop request, the budget front
// and every output file. The CLI's `tune` is its argument parsing plus run_tune; a program that
// embeds sltune gets the same journal, resume and stop by calling it.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "sltune/io/tune_report.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::io {

struct RunOptions {
  std::string out{};  ///< the output folder (made if missing)
  /// Continue the tune recorded in out/journal.jsonl (same problem file and options).
  bool resume = false;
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
  /// Set (by a signal, a GUI, another thread) to stop before the next evaluation: the best gains
  /// so far are written and the reports marked interrupted.
  const std::atomic<bool>* stop = nullptr;
};

/// One tuned gain set and where its files went.
struct TunedSet {
  double budget = 0;  ///< the front's budget; 0 for a single tune
  std::string dir;    ///< gains.yaml, report.json, report.md, condition21_slice.csv
  tune::TuneResult result;
  Verdict verdict;  ///< against the problem's own gains, on validation and the true plant
};

struct TuneRun {
  std::string out;             ///< RunOptions::out
  bool front = false;          ///< a front (out/front.json) rather than a single tune
  std::vector<TunedSet> sets;  ///< one, or one per budget of the front
  bool interrupted = false;
  /// What the CLI prints: per set the verdict line, the result's brief, the tuned gains and
  /// the files written.
  std::string summary() const;
};

/// Tunes `problem` with `options` as RunOptions say and writes every output. The problem file
/// (problem.sim.source) is fingerprinted into the journal, so a resume of another file or other
/// result-changing options is refused. Throws ConfigError (bad options, a resume with nothing or
/// something else to resume, a folder another tune holds) and IoError (an output that cannot be
/// written) before the first rollout where it can. Over MPI every rank calls it: the ranks share
/// the rollouts, rank 0 alone writes, and an error on one is thrown on all.
TuneRun run_tune(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                 const RunOptions& run);

/// A progress display for run_tune: on a terminal one line redrawn at most 10 times a second,
/// elsewhere (a log, a cluster job's output) a line every 10 s.
class ProgressLine {
 public:
  explicit ProgressLine(std::FILE* to);
  void operator()(const tune::Progress& p);
  /// Ends the redrawn line (on a terminal).
  void finish();

 private:
  std::FILE* to_;
  bool tty_;
  std::chrono::steady_clock::duration every_;
  std::chrono::steady_clock::time_point last_;
  bool shown_ = false;
};

/// SIGINT and SIGTERM ask the run to stop while the object lives (the previous handlers are
/// restored after); a second signal ends the program at once with 128 + the signal. One at a
/// time per process.
class StopOnSignals {
 public:
  StopOnSignals();
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  const std::atomic<bool>* flag() const;
  /// 128 + the first signal taken (130 for SIGINT, 143 for SIGTERM); 130 when none was.
  int exit_code() const;
};

/// Runs `f` (on one rank, say) and over MPI lets every rank know whether it failed on any: a
/// ConfigError or IoError on one rank is then a cluster::RankFailure (its message, exit code 2
/// or 3) on all, so that all end together instead of waiting for the failed one.
void on_all_ranks(const std::function<void()>& f);

}  // namespace sltune::io

// What a program needs around a long run: a progress line, a stop on SIGINT/SIGTERM, and over
// MPI the ranks agreeing on a failure. The CLI and the Python module use these; a program that
// embeds sltune may.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

#include "sltune/tune/tuner.hpp"

namespace sltune::app {

/// A progress display for run_tune: on a terminal one line redrawn at most 10 times a second,
/// elsewhere (a log, a cluster job's output) a line every 10 s, and once a line has been shown
/// one when a stage starts. Its evaluations and budget are the whole run's (all stages).
class ProgressLine {
 public:
  explicit ProgressLine(std::FILE* to);
  void operator()(const tune::Progress& p);
  /// The work after the tune (its verdict: app::verdict_cost), in evaluations: `fixed` plus
  /// `share` times the tune's; the tune's ETA includes it.
  void set_after(double fixed, double share) { after_fixed_ = fixed, after_share_ = share; }
  /// A step of a run without evaluations (the verdict, verify): "WHAT (step K of N)", the time
  /// since the line was made and, after a tune, the verdict's ETA at the tune's own rate.
  void step(const std::string& what, int done, int total);
  /// Ends the redrawn line (on a terminal).
  void finish();

 private:
  bool due(bool new_stage);  ///< whether to show a line now (and then from now on)

  std::FILE* to_;
  bool tty_;
  std::chrono::steady_clock::duration every_;
  std::chrono::steady_clock::time_point t0_, last_;
  bool shown_ = false;
  std::string stage_;                               ///< the stage last shown
  double after_fixed_ = 0, after_share_ = 0;        ///< the work after the tune (set_after)
  double rate_ = 0;                                 ///< s per evaluation, of the tune so far
  int evals_ = 0;                                   ///< the tune's evaluations so far
  std::chrono::steady_clock::time_point tune_end_;  ///< the last evaluation's time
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

/// Over MPI rank 0 alone writes and prints.
bool leader();

}  // namespace sltune::app

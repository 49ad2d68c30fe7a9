#include "sltune/app/session.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <string>

#include "sltune/error.hpp"
#include "sltune/eval/cluster.hpp"

namespace sltune::app {
namespace {

constexpr int kBadInputExit = 2, kWriteFailedExit = 3;

// The stop flag of StopOnSignals: a signal handler may touch only lock-free atomics and
// sig_atomic_t.
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
struct sigaction g_previous[2];

extern "C" void on_stop_signal(int sig) {
  if (g_signal != 0) ::_exit(128 + sig);
  g_signal = sig;
  g_stop = true;
}

constexpr int kStopSignals[2] = {SIGINT, SIGTERM};

}  // namespace

bool leader() { return cluster::rank() == 0; }

void on_all_ranks(const std::function<void()>& f) {
  if (!cluster::distributed()) return f();
  std::string failed;
  int code = 0;
  try {
    f();
  } catch (const ConfigError& e) {
    failed = e.what();
    code = kBadInputExit;
  } catch (const IoError& e) {
    failed = e.what();
    code = kWriteFailedExit;
  }
  cluster::allgather({}, failed, code);
}

ProgressLine::ProgressLine(std::FILE* to)
    : to_(to),
      tty_(::isatty(::fileno(to)) != 0),
      every_(tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(10000)),
      t0_(std::chrono::steady_clock::now()),
      last_(t0_ - (tty_ ? every_ : std::chrono::milliseconds(0))) {}

bool ProgressLine::due(bool new_stage) {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < every_ && !(shown_ && new_stage)) return false;  // a stage of a shown run
  last_ = now;
  shown_ = true;
  return true;
}

void ProgressLine::operator()(const tune::Progress& p) {
  rate_ = p.evals > 0 ? p.elapsed / p.evals : 0;
  evals_ = p.evals;
  tune_end_ = std::chrono::steady_clock::now();
  const bool next_stage = p.stage != stage_;
  stage_ = p.stage;
  if (!due(next_stage)) return;
  // At most the budget's evaluations, then the verdict of a tune that used them all.
  const double eta = rate_ * (p.max_evals - p.evals + after_fixed_ + after_share_ * p.max_evals);
  char state[32];
  std::snprintf(state, sizeof state, p.feasible ? "feasible" : "infeasible by %.3g", p.violation);
  std::fprintf(to_, "%s%-16s eval %5d/%-5d best %-11.5g %-22s %6.1f s  ETA <= %5.0f s %s",
               tty_ ? "\r" : "", p.stage.c_str(), p.evals, p.max_evals, p.best, state, p.elapsed,
               eta, tty_ ? "" : "\n");
  std::fflush(to_);
}

void ProgressLine::step(const std::string& what, int done, int total) {
  // A step starts a line once a second at most: a front's replayed verdicts, whose steps take
  // milliseconds, print none but the first.
  const auto now = std::chrono::steady_clock::now();
  const bool shown_run = shown_ && now - last_ >= std::chrono::seconds(1);
  stage_ = what;
  if (!due(shown_run)) return;
  const double elapsed = std::chrono::duration<double>(now - t0_).count();
  char eta[40] = "";
  const double after = after_fixed_ + after_share_ * evals_;  // the verdict of this tune
  if (rate_ > 0 && after > 0)
    std::snprintf(
        eta, sizeof eta, "  ETA %5.0f s",
        std::max(0.0, rate_ * after - std::chrono::duration<double>(now - tune_end_).count()));
  std::fprintf(to_, "%s%s (step %d of %d)  %6.1f s%s%s", tty_ ? "\r" : "", what.c_str(), done + 1,
               total, elapsed, eta, tty_ ? "\x1b[K" : "\n");
  std::fflush(to_);
}

void ProgressLine::finish() {
  if (tty_ && shown_) std::fprintf(to_, "\n");
  shown_ = false;
}

StopOnSignals::StopOnSignals() {
  g_stop = false;
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  for (int i = 0; i < 2; ++i) ::sigaction(kStopSignals[i], &sa, &g_previous[i]);
}

StopOnSignals::~StopOnSignals() {
  for (int i = 0; i < 2; ++i) ::sigaction(kStopSignals[i], &g_previous[i], nullptr);
}

const std::atomic<bool>* StopOnSignals::flag() const { return &g_stop; }

int StopOnSignals::exit_code() const { return 128 + (g_signal != 0 ? g_signal : SIGINT); }

}  // namespace sltune::app

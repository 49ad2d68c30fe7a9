#include "sltune/io/tune_run.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <memory>
#include <sstream>

#include "sltune/error.hpp"
#include "sltune/eval/cluster.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/journal.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/tune/shared_log.hpp"

namespace sltune::io {
namespace {

constexpr int kBadInputExit = 2, kWriteFailedExit = 3;

bool leader() { return cluster::rank() == 0; }

/// The journal of a single tune into `dir`: a new one, or with `resume` the one there.
std::unique_ptr<Journal> open_journal(const std::string& dir, const tune::TuneProblem& problem,
                                      const tune::TuneOptions& options, bool resume) {
  const std::string path = dir + "/journal.jsonl";
  const std::string fingerprint = journal_fingerprint(problem.sim.source, options);
  if (!resume) {
    if (std::filesystem::exists(path))
      std::fprintf(stderr, "sltune: note: starting over; %s is replaced (--resume continues it)\n",
                   path.c_str());
    return Journal::create(path, fingerprint);
  }
  std::string warning;
  std::unique_ptr<Journal> journal = Journal::resume(path, fingerprint, &warning);
  if (!warning.empty()) std::fprintf(stderr, "sltune: warning: %s\n", warning.c_str());
  std::fprintf(stderr, "resuming: replaying %d recorded evaluation(s)\n", journal->recorded());
  return journal;
}

void write_set(const TunedSet& s, const tune::TuneProblem& problem,
               const tune::TuneOptions& options) {
  make_output_dir(s.dir);
  write_gains(s.dir + "/gains.yaml", gains_from_result(problem, options, s.result));
  write_file_atomic(s.dir + "/report.json",
                    tune_report_json(problem, options, s.result, s.verdict));
  write_file_atomic(s.dir + "/report.md",
                    tune_report_markdown(problem, options, s.result, s.verdict));
  write_file_atomic(
      s.dir + "/condition21_slice.csv",
      condition21_slice_csv(tune::condition21_slice(problem.space, s.result.designs.front())));
}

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

TuneRun run_tune(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                 const RunOptions& run) {
  const bool front = !run.front.empty();
  std::unique_ptr<FolderLock> lock;
  std::unique_ptr<Journal> journal;
  on_all_ranks([&] {
    options.validate(problem.space, problem.eval, problem.sim.source);
    if (!leader()) return;
    make_output_dir(run.out);
    lock = std::make_unique<FolderLock>(run.out);
    if (front && run.resume)
      throw ConfigError(run.out, "--resume: a --front run keeps no journal to resume");
    if (!front) journal = open_journal(run.out, problem, options, run.resume);
    if (run.front_from.empty()) return;
    const double own = tune::own_budget(problem, run.front_of);
    const bool peak = run.front_of == tune::FrontOf::peak;
    if (std::find(run.front.begin(), run.front.end(), own) == run.front.end())
      throw ConfigError(run.front_from,
                        own > 0 ? "--from: the front has no point at the problem's own " +
                                      std::string(peak ? "peak budget " : "settled allowance ") +
                                      format_number(own) +
                                      (peak ? " (constraints.peak_u_relative)"
                                            : " (constraints.settled_rms_relative)") +
                                      "; add it to --front"
                                : std::string("--from: the problem sets no constraints.") +
                                      (peak ? "peak_u_relative" : "settled_rms_relative") +
                                      ", so no point of the front is its own tune");
    journal = Journal::read(run.front_from + "/journal.jsonl",
                            journal_fingerprint(problem.sim.source, options));
  });
  // Over MPI every rank follows rank 0's journal, and a stop asked for on any rank is taken by
  // all at the same evaluation.
  tune::SharedLog shared(journal.get());
  tune::EvaluationLog* log = journal.get();
  if (cluster::distributed() && (!front || !run.front_from.empty())) log = &shared;
  cluster::set_stop_request(run.stop);
  const std::atomic<bool>* stop = cluster::distributed() ? &cluster::stop_agreed() : run.stop;
  const tune::ProgressFn progress = leader() ? run.progress : tune::ProgressFn{};

  TuneRun out;
  out.out = run.out;
  out.front = front;
  if (front) {
    for (auto& p : tune::tune_front(problem, options, run.front, run.front_of, progress, stop, log))
      out.sets.push_back(
          {p.budget, run.out + "/front/" + format_number(p.budget), std::move(p.result), {}});
  } else {
    out.sets.push_back({0, run.out, tune::tune(problem, options, progress, stop, log), {}});
  }
  for (TunedSet& s : out.sets) {
    s.verdict =
        verdict(tune::at_budget(problem, run.front_of, s.budget), s.result, options.threads);
    out.interrupted = out.interrupted || s.result.interrupted;
  }
  on_all_ranks([&] {
    if (!leader()) return;
    for (const TunedSet& s : out.sets)
      write_set(s, tune::at_budget(problem, run.front_of, s.budget), options);
    if (!front) return;
    std::vector<tune::FrontPoint> points;
    std::vector<Verdict> verdicts;
    for (const TunedSet& s : out.sets) {
      points.push_back({s.budget, s.result});
      verdicts.push_back(s.verdict);
    }
    write_file_atomic(run.out + "/front.json", front_json(problem, run.front_of, points, verdicts));
  });
  return out;
}

std::string TuneRun::summary() const {
  std::ostringstream s;
  for (const TunedSet& t : sets) {
    if (t.budget > 0) s << "budget " << format_number(t.budget) << ": ";
    s << verdict_line(t.verdict) << "\n" << t.result.brief() << "\n";
    for (size_t i = 0; i < t.result.designs.size(); ++i) {
      const std::string& name = t.result.case_names[i];
      s << (name.empty() ? "tuned:" : name + ":");
      char value[32];
      for (int k = 0; k < control::Design<double>::kSize; ++k) {
        std::snprintf(value, sizeof value, "%.6g", t.result.designs[i][k]);
        s << " " << control::Design<double>::kNames[k] << "=" << value;
      }
      s << "\n";
    }
    s << "wrote " << t.dir << "/gains.yaml, report.json, report.md, condition21_slice.csv\n";
  }
  if (front) s << "wrote " << out << "/front.json and front/<budget>/\n";
  return s.str();
}

ProgressLine::ProgressLine(std::FILE* to)
    : to_(to),
      tty_(::isatty(::fileno(to)) != 0),
      every_(tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(10000)),
      last_(std::chrono::steady_clock::now() - (tty_ ? every_ : std::chrono::milliseconds(0))) {}

void ProgressLine::operator()(const tune::Progress& p) {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < every_) return;
  last_ = now;
  shown_ = true;
  const double eta = p.evals > 0 ? p.elapsed / p.evals * (p.max_evals - p.evals) : 0;
  char state[32];
  std::snprintf(state, sizeof state, p.feasible ? "feasible" : "infeasible by %.3g", p.violation);
  std::fprintf(to_, "%s%-16s eval %5d/%-5d best %-11.5g %-22s %6.1f s  ETA <= %5.0f s %s",
               tty_ ? "\r" : "", p.stage.c_str(), p.evals, p.max_evals, p.best, state, p.elapsed,
               eta, tty_ ? "" : "\n");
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

}  // namespace sltune::io

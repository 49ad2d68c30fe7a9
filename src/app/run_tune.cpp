#include "sltune/app/run_tune.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sltune/app/checks.hpp"
#include "sltune/app/session.hpp"
#include "sltune/app/verdict.hpp"
#include "sltune/error.hpp"
#include "sltune/eval/cluster.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/journal.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/tune_report.hpp"
#include "sltune/tune/shared_log.hpp"

namespace sltune::app {
namespace {

namespace fs = std::filesystem;

/// The files a single tune writes into its folder, beside journal.jsonl.
constexpr const char* kSetFiles[] = {"gains.yaml", "report.json", "report.md",
                                     "condition21_slice.csv"};

/// Whether DIR/report.json says the run that wrote it was stopped before its end.
bool interrupted_report(const std::string& dir) {
  std::ifstream in(dir + "/report.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && j.value("interrupted", false);
}

/// Refuses to tune into a folder that holds another tune's results (a finished tune is lost to a
/// repeated command otherwise); the message says what is there and which option continues or
/// replaces it.
void refuse_to_replace_tune(const std::string& dir, const std::string& fingerprint) {
  const std::string journal = dir + "/journal.jsonl";
  const bool has_journal = fs::exists(journal), has_gains = fs::exists(dir + "/gains.yaml");
  if (!has_journal && !has_gains) return;
  if (has_gains && (!has_journal || !interrupted_report(dir)))
    throw ConfigError(dir, std::string("holds a finished tune (gains.yaml") +
                               (has_journal ? ", journal.jsonl" : "") +
                               "); --overwrite replaces it");
  int recorded = -1;
  try {
    recorded = io::Journal::read(journal, fingerprint)->recorded();
  } catch (const ConfigError&) {
  }
  if (recorded < 0)
    throw ConfigError(dir,
                      "holds another tune's journal (journal.jsonl: another problem file or other "
                      "options); --overwrite replaces it");
  throw ConfigError(dir, std::string("holds ") + (has_gains ? "an interrupted" : "an unfinished") +
                             " tune of this problem (journal.jsonl, " + std::to_string(recorded) +
                             " evaluations); --resume continues it, --overwrite replaces it");
}

/// The journal of a single tune into `dir`: a new one, or with `resume` the one there.
std::unique_ptr<io::Journal> open_journal(const std::string& dir, const std::string& fingerprint,
                                          bool resume) {
  const std::string path = dir + "/journal.jsonl";
  if (!resume) return io::Journal::create(path, fingerprint);
  std::string warning;
  std::unique_ptr<io::Journal> journal = io::Journal::resume(path, fingerprint, &warning);
  if (!warning.empty()) std::fprintf(stderr, "sltune: warning: %s\n", warning.c_str());
  std::fprintf(stderr, "resuming: replaying %d recorded evaluation(s)\n", journal->recorded());
  return journal;
}

void write_set(const TunedSet& s, const tune::TuneOptions& options, const std::string& node) {
  io::make_output_dir(s.dir);
  io::GainSet gains = io::gains_from_result(s.problem, options, s.result);
  gains.node = node;
  io::write_gains(s.dir + "/gains.yaml", gains);
  io::write_file_atomic(s.dir + "/report.json",
                        io::tune_report_json(s.problem, options, s.result, s.verdict));
  io::write_file_atomic(s.dir + "/report.md",
                        io::tune_report_markdown(s.problem, options, s.result, s.verdict));
  io::write_file_atomic(s.dir + "/condition21_slice.csv",
                        io::condition21_slice_csv(
                            tune::condition21_slice(s.problem.space, s.result.designs.front())));
}

/// The journal of --from: the finished tune whose result is the front's point at the problem's
/// own budget.
std::unique_ptr<io::Journal> front_from_journal(const tune::TuneProblem& problem,
                                                const std::string& fingerprint,
                                                const RunOptions& run) {
  const double own = tune::own_budget(problem, run.front_of);
  const bool peak = run.front_of == tune::FrontOf::peak;
  if (std::find(run.front.begin(), run.front.end(), own) == run.front.end())
    throw ConfigError(run.front_from,
                      own > 0 ? "--from: the front has no point at the problem's own " +
                                    std::string(peak ? "peak budget " : "settled allowance ") +
                                    io::format_number(own) +
                                    (peak ? " (constraints.peak_u_relative)"
                                          : " (constraints.settled_rms_relative)") +
                                    "; add it to --front"
                              : std::string("--from: the problem sets no constraints.") +
                                    (peak ? "peak_u_relative" : "settled_rms_relative") +
                                    ", so no point of the front is its own tune");
  return io::Journal::read(run.front_from + "/journal.jsonl", fingerprint);
}

}  // namespace

TuneRun run_tune(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                 const RunOptions& run) {
  const bool front = !run.front.empty(), files = !run.out.empty();
  std::unique_ptr<io::FolderLock> lock;
  std::unique_ptr<io::Journal> journal;
  on_all_ranks([&] {
    options.validate(problem.space, problem.eval, problem.sim.source);
    io::check_node_name(run.node_name, "--node-name");
    if (!leader()) return;
    const std::string fingerprint =
        io::journal_fingerprint(problem.sim.source, options, problem.sim.reference_files);
    if (run.resume && (front || !files))
      throw ConfigError(files ? run.out : problem.sim.source,
                        front ? "--resume: a --front run keeps no journal to resume"
                              : "--resume: a run without an output folder keeps no journal");
    if (files) {
      io::make_output_dir(run.out);
      lock = std::make_unique<io::FolderLock>(run.out);
      if (front)
        refuse_to_replace(run.out, {"front.json"}, "a finished front", run.overwrite);
      else if (!run.overwrite && !run.resume)
        refuse_to_replace_tune(run.out, fingerprint);
      if (run.overwrite && !front)  // no earlier gains beside a new journal, should this stop
        for (const char* f : kSetFiles) fs::remove(run.out + "/" + f);
      if (!front) journal = open_journal(run.out, fingerprint, run.resume);
    }
    if (!run.front_from.empty()) journal = front_from_journal(problem, fingerprint, run);
  });
  // Over MPI every rank follows rank 0's journal, and a stop asked for on any rank is taken by
  // all at the same evaluation.
  tune::SharedLog shared(journal.get());
  tune::EvaluationLog* log = journal.get();
  if (cluster::distributed() && ((!front && files) || !run.front_from.empty())) log = &shared;
  cluster::set_stop_request(run.stop);
  const std::atomic<bool>* stop = cluster::distributed() ? &cluster::stop_agreed() : run.stop;
  const tune::ProgressFn progress = leader() ? run.progress : tune::ProgressFn{};

  TuneRun out;
  out.out = run.out;
  out.front = front;
  const auto add = [&](double budget, std::string dir, tune::TuneResult result) {
    out.sets.push_back({budget,
                        files ? std::move(dir) : std::string(),
                        tune::at_budget(problem, run.front_of, budget),
                        std::move(result),
                        {}});
  };
  if (front) {
    for (auto& p : tune::tune_front(problem, options, run.front, run.front_of, progress, stop, log))
      add(p.budget, run.out + "/front/" + io::format_number(p.budget), std::move(p.result));
  } else {
    add(0, run.out, tune::tune(problem, options, progress, stop, log));
  }
  for (TunedSet& s : out.sets) {
    s.verdict = verdict(s.problem, s.result, options.threads, run.box,
                        leader() ? run.steps : eval::StepFn{});
    out.interrupted = out.interrupted || s.result.interrupted;
  }
  if (!files) return out;
  on_all_ranks([&] {
    if (!leader()) return;
    for (const TunedSet& s : out.sets) write_set(s, options, run.node_name);
    if (!front) return;
    std::vector<tune::FrontPoint> points;
    std::vector<eval::Verdict> verdicts;
    for (const TunedSet& s : out.sets) {
      points.push_back({s.budget, s.result});
      verdicts.push_back(s.verdict);
    }
    io::write_file_atomic(run.out + "/front.json",
                          io::front_json(problem, run.front_of, points, verdicts));
  });
  return out;
}

std::string TuneRun::summary() const {
  std::ostringstream s;
  for (const TunedSet& t : sets) {
    if (t.budget > 0) s << "budget " << io::format_number(t.budget) << ": ";
    s << io::verdict_line(t.verdict) << "\n" << t.result.brief() << "\n";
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
    if (const std::string b = io::at_bounds_line(t.problem, t.result); !b.empty()) s << b << "\n";
    if (!t.dir.empty())
      s << "wrote " << t.dir << "/gains.yaml, report.json, report.md, condition21_slice.csv\n";
  }
  if (front && !out.empty()) s << "wrote " << out << "/front.json and front/<budget>/\n";
  return s.str();
}

}  // namespace sltune::app

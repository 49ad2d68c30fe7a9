// The sltune command line: parse arguments, call the library, map errors to exit codes
// (0 success, 1 a check failed, 2 bad input, 3 an output could not be written, 4 an MPI rank
// failed, 130/143 a tune stopped by SIGINT/SIGTERM). Under mpirun, tune and compare share their
// rollouts among the ranks and rank 0 alone prints and writes; the other commands run on rank 0.
#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "bench.hpp"
#include "sltune/eval/cluster.hpp"
#include "sltune/sltune.hpp"

namespace {

using namespace sltune;

constexpr int kBadInput = 2;
constexpr int kWriteFailed = 3;

struct Common {
  std::string problem, gains;
};

sim::Problem load_with_gains(const Common& c) {
  sim::Problem p = io::load_problem(c.problem);
  if (!c.gains.empty()) io::apply_gains(p, io::load_gains(c.gains, p));
  return p;
}

int run_simulate(const Common& c, const std::vector<std::string>& case_names,
                 const std::string& mode_name, const std::string& out_dir) {
  const sim::Problem p = load_with_gains(c);
  const std::vector<const sim::Scenario*> cases = io::select_cases(p, case_names, "--case");
  const sim::Mode mode = mode_name.empty()        ? p.settings.mode
                         : mode_name == "sampled" ? sim::Mode::kSampled
                                                  : sim::Mode::kContinuous;

  std::vector<io::CaseRun> runs;
  std::vector<std::string> csvs;
  const auto columns = sim::trace_columns(p);
  for (const sim::Scenario* s : cases) {
    sim::Trace trace(p.dof(), 0);
    runs.push_back({s, mode, sim::simulate(p, *s, s->design, mode, &trace)});
    csvs.push_back(io::trace_csv(columns, trace));
  }

  io::make_output_dir(out_dir);
  for (size_t i = 0; i < runs.size(); ++i)
    io::write_file_atomic(out_dir + "/" + runs[i].scenario->name + ".csv", csvs[i]);
  io::write_file_atomic(out_dir + "/summary.json", io::summary_json(p, runs));

  const auto names = p.coordinates();
  std::printf("%-12s %-10s %-9s", "case", "mode", "status");
  for (const auto& n : names) std::printf(" %12s", ("rms e:" + n).c_str());
  std::printf("   (after t = %g s)\n", p.settings.settling_time);
  for (const auto& run : runs) {
    const auto& r = run.result;
    std::printf("%-12s %-10s %-9s", run.scenario->name.c_str(),
                std::string(sim::to_string(mode)).c_str(),
                r.diverged ? ("t=" + io::format_number(r.t_fail)).c_str() : "ok");
    for (int i = 0; i < p.dof(); ++i)
      std::printf(" %12.3e", r.settled.samples && !r.diverged
                                 ? std::sqrt(r.settled.sum_sq(i) / r.settled.samples)
                                 : NAN);
    std::printf("%s\n", r.diverged ? "  DIVERGED" : "");
  }
  std::printf("wrote %zu CSV file(s) and summary.json to %s\n", runs.size(), out_dir.c_str());
  return 0;
}

bool leader() { return cluster::rank() == 0; }

struct TuneArgs {
  std::vector<std::string> optimizers;
  int threads = -1, max_evals = -1, multistart = -1, restarts = -1;
  long long seed = -1;
  bool per_case = false, resume = false;
  std::string out, from, front_of = "peak";
  std::vector<double> front;
};

int run_tune(const Common& c, const TuneArgs& a) {
  tune::TuneProblem tp;
  io::on_all_ranks([&] { tp = io::load_tune_problem(c.problem); });
  tune::TuneOptions o = tp.options;
  if (!a.optimizers.empty()) o.stages = a.optimizers;
  if (a.threads >= 0) o.threads = a.threads;
  if (a.max_evals > 0) o.max_evals = a.max_evals;
  if (a.multistart > 0) o.multistart = a.multistart;
  if (a.restarts > 0) o.restarts = a.restarts;
  if (a.seed >= 0) o.seed = static_cast<std::uint64_t>(a.seed);
  o.per_case = o.per_case || a.per_case;

  io::ProgressLine line(stderr);
  const io::StopOnSignals signals;
  io::RunOptions run;
  run.out = a.out;
  run.resume = a.resume;
  run.front = a.front;
  run.front_from = a.from;
  run.front_of = *tune::front_of(a.front_of);  // CLI11 admits only the two names
  run.progress = std::ref(line);
  run.stop = signals.flag();
  const io::TuneRun r = io::run_tune(tp, o, run);
  line.finish();
  if (leader()) std::printf("%s", r.summary().c_str());
  return r.interrupted ? signals.exit_code() : 0;
}

/// The gain sets of compare and verify: each file (labelled by its folder, else its name),
/// then with `paper` the problem's own.
std::vector<eval::LabelledGains> load_sets(const tune::TuneProblem& tp,
                                           const std::vector<std::string>& gain_files, bool paper) {
  std::vector<eval::LabelledGains> sets;
  for (const auto& f : gain_files) {
    const io::GainSet g = io::load_gains(f, tp.sim);
    eval::LabelledGains l{std::filesystem::path(f).parent_path().filename().string(), {}};
    if (l.label.empty()) l.label = std::filesystem::path(f).stem().string();
    for (const auto& cs : tp.sim.cases) l.per_case.push_back(*g.for_case(cs.name));
    sets.push_back(l);
  }
  if (paper) sets.push_back(eval::problem_gains(tp.sim));
  for (size_t i = 0; i < sets.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (sets[i].label == sets[j].label) sets[i].label += " (" + std::to_string(i + 1) + ")";
  return sets;
}

int run_compare(const Common& c, const std::vector<std::string>& gain_files, bool paper,
                int threads, const std::string& out) {
  tune::TuneProblem tp;
  std::vector<eval::LabelledGains> sets;
  io::on_all_ranks([&] {
    tp = io::load_tune_problem(c.problem);
    sets = load_sets(tp, gain_files, paper);
    if (sets.size() < 2)
      throw ConfigError(c.problem,
                        "compare needs two gain sets: --gains A --gains B, or --gains A --paper");
  });
  const std::vector<eval::Comparison> cmps = eval::compare_standard(tp.sim, tp.eval, sets, threads);
  io::on_all_ranks([&] {
    if (!leader()) return;
    const std::string md = io::comparison_markdown(cmps) + "\n" +
                           eval::adoption_markdown(eval::adoption(cmps, 0, tp.eval.constraints),
                                                   sets.front().label, sets.back().label);
    if (!out.empty()) {
      io::make_output_dir(out);
      io::write_file_atomic(out + "/compare.md", md);
      io::write_file_atomic(out + "/compare.json", io::comparison_json(cmps));
    }
    std::printf("%s", md.c_str());
  });
  return 0;
}

struct VerifyArgs {
  std::vector<std::string> gains;
  bool paper = false;
  std::string out;
  eval::VerifyOptions options;
};

int run_verify(const Common& c, const VerifyArgs& a) {
  const tune::TuneProblem tp = io::load_tune_problem(c.problem);
  const std::vector<eval::LabelledGains> sets = load_sets(tp, a.gains, a.paper);
  if (sets.empty())
    throw ConfigError(c.problem, "verify needs a gain set: --gains A, --paper, or both");
  if (!a.out.empty()) io::make_output_dir(a.out);
  const eval::Verification v = eval::verify(tp.sim, tp.eval, sets, a.options);
  const std::string md = io::verification_markdown(v);
  if (!a.out.empty()) {
    io::write_file_atomic(a.out + "/verify.md", md);
    io::write_file_atomic(a.out + "/verify.json", io::verification_json(v));
  }
  std::printf("%s", md.c_str());
  return 0;
}

/// A shipped problem: in the source tree this program was built from, else where it is installed.
std::string shipped(const std::string& name) {
  const std::string source = std::string(SLTUNE_PROBLEMS_SOURCE) + "/" + name;
  return std::filesystem::exists(source) ? source
                                         : std::string(SLTUNE_PROBLEMS_INSTALLED) + "/" + name;
}

/// Runs the tools/plot package (matplotlib, Debian's /usr/bin/python3) on DIR.
int run_plot(const std::string& dir) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("SLTUNE_PLOT_SCRIPT")) candidates.emplace_back(env);
  candidates.emplace_back(SLTUNE_PLOT_SCRIPT_SOURCE);
  candidates.emplace_back(SLTUNE_PLOT_SCRIPT_INSTALLED);
  std::string script;
  for (const auto& c : candidates)
    if (std::filesystem::exists(c)) {
      script = c;
      break;
    }
  if (script.empty()) throw ConfigError(SLTUNE_PLOT_SCRIPT_INSTALLED, "plot package not found");
  if (!std::filesystem::is_directory(dir)) throw ConfigError(dir, "not a folder");
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
  };
  const int rc = std::system(("/usr/bin/python3 " + quote(script) + " " + quote(dir)).c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 1;
}

int run_check(const Common& c) {
  const sim::Problem p = load_with_gains(c);
  bool ok = true;
  std::printf("condition (21): (k2 + alpha_d)(k1 + alpha_d k2d) > k1d alpha_d at k1_0, k2_0\n");
  for (const auto& s : p.cases) {
    const auto& d = s.design;
    const double m = control::condition21_margin(d, d.k1_0, d.k2_0);
    ok = ok && m > 0;
    std::printf("%-12s margin %12.6g  %s\n", s.name.c_str(), m, m > 0 ? "ok" : "FAILS");
  }
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const cluster::Session session(&argc, &argv);
  CLI::App app{"sltune: simulate and tune simple-learning robust tracking controllers"};
  app.require_subcommand(1);
  Common common;

  auto* sim_cmd = app.add_subcommand("simulate", "Simulate a problem's cases; write CSV + summary");
  std::vector<std::string> case_names;
  std::string mode, out_dir;
  sim_cmd->add_option("problem", common.problem, "problem file (YAML)")->required();
  sim_cmd->add_option("--case", case_names, "case to run (repeatable; default all)");
  sim_cmd->add_option("--gains", common.gains, "gain file (overrides the problem's gains)");
  sim_cmd->add_option("--mode", mode, "continuous or sampled (default: the problem's)")
      ->check(CLI::IsMember({"continuous", "sampled"}));
  sim_cmd->add_option("--out", out_dir, "output folder")->required();

  auto* check_cmd = app.add_subcommand("check", "Check condition (21) for every case");
  check_cmd->add_option("problem", common.problem, "problem file (YAML)")->required();
  check_cmd->add_option("--gains", common.gains, "gain file (overrides the problem's gains)");

  auto* tune_cmd =
      app.add_subcommand("tune", "Tune the SL design parameters; write gains + report");
  TuneArgs targs;
  tune_cmd->add_option("problem", common.problem, "problem file (YAML)")->required();
  tune_cmd->add_option("--out", targs.out, "output folder")->required();
  tune_cmd->add_option("--optimizer", targs.optimizers,
                       "stage(s): nlopt:ALGORITHM or ceres (repeat for a pipeline)");
  tune_cmd->add_option("--threads", targs.threads, "parallel rollouts (default: all cores)");
  tune_cmd->add_option("--seed", targs.seed, "seed of the optimiser")
      ->check(CLI::NonNegativeNumber);
  tune_cmd->add_option("--max-evals", targs.max_evals, "evaluations per stage")
      ->check(CLI::PositiveNumber);
  tune_cmd->add_option("--multistart", targs.multistart, "starts of local stages")
      ->check(CLI::PositiveNumber);
  tune_cmd
      ->add_option("--restarts", targs.restarts,
                   "seeded runs of the pipeline, the best on the held-out plants kept")
      ->check(CLI::PositiveNumber);
  tune_cmd->add_flag("--per-case", targs.per_case, "one gain set per case");
  tune_cmd->add_flag("--resume", targs.resume,
                     "continue the tune recorded in DIR/journal.jsonl (same problem and options)");
  tune_cmd
      ->add_option("--front", targs.front,
                   "budgets, e.g. 1.0,1.05,1.1,1.2: one tune each (DIR/front.json)")
      ->delimiter(',');
  tune_cmd
      ->add_option("--front-of", targs.front_of,
                   "with --front: what the budgets are, peak (constraints.peak_u_relative, the "
                   "default) or settled (constraints.settled_rms_relative)")
      ->check(CLI::IsMember({"peak", "settled"}))
      ->needs("--front");
  tune_cmd
      ->add_option("--from", targs.from,
                   "with --front: a finished tune (DIR of `sltune tune`, same problem and "
                   "options), the front's point at the problem's own budget")
      ->needs("--front");

  auto* cmp_cmd =
      app.add_subcommand("compare", "Compare gain sets on the validation set and the true plant");
  std::vector<std::string> cmp_gains;
  bool cmp_paper = false;
  int cmp_threads = 0;
  std::string cmp_out;
  cmp_cmd->add_option("problem", common.problem, "problem file (YAML)")->required();
  cmp_cmd->add_option("--gains", cmp_gains, "gain file (repeatable)")->required();
  cmp_cmd->add_flag("--paper", cmp_paper, "also the problem's own (the paper's) gains");
  cmp_cmd->add_option("--threads", cmp_threads, "parallel rollouts (default: all cores)");
  cmp_cmd->add_option("--out", cmp_out, "also write compare.md and compare.json here");

  auto* ver_cmd = app.add_subcommand(
      "verify", "Worst plant of the uncertainty box per gain set, and a scenario certificate");
  VerifyArgs vargs;
  ver_cmd->add_option("problem", common.problem, "problem file (YAML)")->required();
  ver_cmd->add_option("--gains", vargs.gains,
                      "gain file (repeatable; the last set is the reference)");
  ver_cmd->add_flag("--paper", vargs.paper,
                    "also the problem's own (the paper's) gains, the reference");
  ver_cmd->add_option("--out", vargs.out, "also write verify.md and verify.json here");
  ver_cmd
      ->add_option("--points", vargs.options.search_points,
                   "Sobol points of the search (after the box's corners)")
      ->check(CLI::NonNegativeNumber);
  ver_cmd
      ->add_option("--iterations", vargs.options.polish_iterations,
                   "compass-search iterations per target")
      ->check(CLI::NonNegativeNumber);
  ver_cmd
      ->add_option("--epsilon", vargs.options.epsilon,
                   "certificate: violation level (default 0.01)")
      ->check(CLI::Range(1e-9, 0.999999));
  ver_cmd->add_option("--beta", vargs.options.beta, "certificate: 1 - confidence (default 1e-3)")
      ->check(CLI::Range(1e-300, 0.999999));
  ver_cmd
      ->add_option("--budget", vargs.options.budget,
                   "certificate: peak |u_i| allowed, x the reference's worst case (default: "
                   "peak_u_relative)")
      ->check(CLI::PositiveNumber);
  ver_cmd->add_option("--seed", vargs.options.seed,
                      "seed of the search and the certificate's plants");
  ver_cmd->add_option("--threads", vargs.options.threads, "parallel rollouts (default: all cores)")
      ->check(CLI::NonNegativeNumber);

  auto* plot_cmd = app.add_subcommand("plot", "Figures and report.md/html from the outputs in DIR");
  std::string plot_dir;
  plot_cmd->add_option("dir", plot_dir, "folder with simulate/tune/compare outputs")->required();

  auto* bench_cmd =
      app.add_subcommand("bench", "Time rollouts, batches, gradients, threads and a tune");
  cli::BenchArgs bargs;
  bench_cmd->add_option("problem", bargs.problem,
                        "problem file (default: the shipped ppr_robust.yaml)");
  bench_cmd->add_option("--threads", bargs.threads, "threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  bench_cmd->add_flag("--json", bargs.json, "print one JSON object");
  bench_cmd->add_flag("--skip-tune", bargs.skip_tune, "leave out the default tune");
  bench_cmd->add_flag("--rollout-only", bargs.rollout_only,
                      "only case1_rollout_us and case1_rollout_us_batch (a few seconds)");
  bench_cmd->add_flag("--scaling", bargs.scaling, "also evaluations of 64..4096 plants, 35..140 s");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return leader() ? app.exit(e) : 0;
  } catch (const CLI::ParseError& e) {
    if (leader()) app.exit(e);
    return kBadInput;
  }
  // Under mpirun, only tune and compare share their work; rank 0 runs the others alone.
  if (!tune_cmd->parsed() && !cmp_cmd->parsed()) {
    if (!leader()) return 0;
    cluster::go_local();
  }
  try {
    if (sim_cmd->parsed()) return run_simulate(common, case_names, mode, out_dir);
    if (tune_cmd->parsed()) return run_tune(common, targs);
    if (cmp_cmd->parsed()) return run_compare(common, cmp_gains, cmp_paper, cmp_threads, cmp_out);
    if (ver_cmd->parsed()) return run_verify(common, vargs);
    if (plot_cmd->parsed()) return run_plot(plot_dir);
    if (bench_cmd->parsed()) {
      if (bargs.problem.empty()) bargs.problem = shipped("ppr_robust.yaml");
      bargs.urdf_ppr = shipped("ppr_paper_urdf.yaml");
      bargs.urdf6 = shipped("ur5e_robust.yaml");
      return cli::run_bench(bargs);
    }
    return run_check(common);
  } catch (const cluster::RankFailure& e) {  // every rank knows of it: rank 0 tells
    if (leader())
      std::fprintf(stderr, "%s%s\n",
                   e.exit_code == cluster::kRankFailedExit ? "sltune: error: " : "", e.what());
    return e.exit_code;
  } catch (const ConfigError& e) {  // from the same inputs on every rank
    if (leader()) std::fprintf(stderr, "%s\n", e.what());
    return kBadInput;
  } catch (const IoError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    if (cluster::distributed()) cluster::abort_all(kWriteFailed);
    return kWriteFailed;
  } catch (const std::exception& e) {
    if (!cluster::distributed()) {
      std::fprintf(stderr, "sltune: error: %s\n", e.what());
      return kBadInput;
    }
    // The other ranks cannot know of this one's error: end the run rather than leave them waiting.
    std::fprintf(stderr, "sltune: error: rank %d: %s\n", cluster::rank(), e.what());
    cluster::abort_all(cluster::kRankFailedExit);
  }
}

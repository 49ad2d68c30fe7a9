// The sltune command line: parse arguments, call the library, map errors to exit codes
// (0 success, 1 a check failed, 2 bad input, 3 an output could not be written, 4 an MPI rank
// failed, 130/143 a tune stopped by SIGINT/SIGTERM). Under mpirun, tune and compare share their
// rollouts among the ranks and rank 0 alone prints and writes; the other commands run on rank 0.
#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <cmath>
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

/// Prints what the loader warns of in `p` (once, on the leader).
void print_warnings(const sim::Problem& p) {
  if (app::leader())
    for (const std::string& w : p.warnings) std::fprintf(stderr, "%s\n", w.c_str());
}

tune::TuneProblem load_tune(const std::string& path) {
  tune::TuneProblem tp = io::load_tune_problem(path);
  print_warnings(tp.sim);
  return tp;
}

sim::Problem load_with_gains(const Common& c) {
  sim::Problem p = io::load_problem(c.problem);
  print_warnings(p);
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
    char status[32] = "ok";
    if (r.diverged) std::snprintf(status, sizeof status, "t=%g", r.t_fail);  // t=0.95
    std::printf("%-12s %-10s %-9s", run.scenario->name.c_str(),
                std::string(sim::to_string(mode)).c_str(), status);
    for (int i = 0; i < p.dof(); ++i)
      std::printf(" %12.3e", r.settled.samples && !r.diverged
                                 ? std::sqrt(r.settled.sum_sq(i) / r.settled.samples)
                                 : NAN);
    std::printf("%s\n", r.diverged ? "  DIVERGED" : "");
  }
  std::printf("wrote %zu CSV file(s) and summary.json to %s\n", runs.size(), out_dir.c_str());
  return 0;
}

struct TuneArgs {
  std::vector<std::string> optimizers;
  int threads = -1, max_evals = -1, multistart = -1, restarts = -1;
  long long seed = -1;
  bool per_case = false, resume = false, overwrite = false, no_box = false;
  std::string out, from, front_of = "peak", node_name = "sl_controller";
  std::vector<double> front;
};

int run_tune(const Common& c, const TuneArgs& a) {
  tune::TuneProblem tp;
  app::on_all_ranks([&] { tp = load_tune(c.problem); });
  tune::TuneOptions o = tp.options;
  if (!a.optimizers.empty()) o.stages = a.optimizers;
  if (a.threads >= 0) o.threads = a.threads;
  if (a.max_evals > 0) o.max_evals = a.max_evals;
  if (a.multistart > 0) o.multistart = a.multistart;
  if (a.restarts > 0) o.restarts = a.restarts;
  if (a.seed >= 0) o.seed = static_cast<std::uint64_t>(a.seed);
  o.per_case = o.per_case || a.per_case;

  app::ProgressLine line(stderr);
  const app::StopOnSignals signals;
  app::RunOptions run;
  run.out = a.out;
  run.resume = a.resume;
  run.overwrite = a.overwrite;
  run.box = !a.no_box;
  run.node_name = a.node_name;
  run.front = a.front;
  run.front_from = a.from;
  run.front_of = *tune::front_of(a.front_of);  // CLI11 admits only the two names
  run.progress = std::ref(line);
  run.steps = [&line](const std::string& what, int done, int total) {
    line.step(what, done, total);
  };
  if (a.front.empty()) {
    const app::VerdictCost cost = app::verdict_cost(tp, run.box);
    line.set_after(cost.fixed, cost.share);
  }
  run.stop = signals.flag();
  const app::TuneRun r = app::run_tune(tp, o, run);
  line.finish();
  if (app::leader()) std::printf("%s", r.summary().c_str());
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
  return app::gain_sets(std::move(sets), tp.sim, paper);
}

struct CheckArgs {  ///< compare's, verify's and crosscheck's
  std::vector<std::string> gains;
  bool paper = false, overwrite = false, tables = false;
  int threads = 0;
  std::string out;
  std::string plants, set;  ///< crosscheck's: a verify.json whose worst plants run too, its set
  bool default_integrator = false;  ///< crosscheck's
  eval::VerifyOptions options;      ///< verify's
};

int run_compare(const Common& c, const CheckArgs& a) {
  tune::TuneProblem tp;
  std::vector<eval::LabelledGains> sets;
  app::on_all_ranks([&] {
    tp = load_tune(c.problem);
    sets = load_sets(tp, a.gains, a.paper);
    if (sets.size() < 2)
      throw ConfigError(c.problem,
                        "compare needs two gain sets: --gains A --gains B, or --gains A --paper");
  });
  const app::CompareRun r = app::run_compare(tp, sets, a.threads, a.out, a.overwrite);
  if (app::leader()) std::printf("%s", (a.tables ? r.markdown : r.summary).c_str());
  return 0;
}

int run_verify(const Common& c, const CheckArgs& a) {
  const tune::TuneProblem tp = load_tune(c.problem);
  const std::vector<eval::LabelledGains> sets = load_sets(tp, a.gains, a.paper);
  if (sets.empty())
    throw ConfigError(c.problem, "verify needs a gain set: --gains A, --paper, or both");
  app::ProgressLine line(stderr);
  eval::VerifyOptions o = a.options;
  o.progress = [&line](const std::string& what, int done, int total) {
    line.step("verify: " + what, done, total);
  };
  const app::VerifyRun r = app::run_verify(tp, sets, o, a.out, a.overwrite);
  line.finish();
  std::printf("%s", (a.tables ? r.markdown : r.summary).c_str());
  // A sign-off: 1 when a set of --gains (not the problem's own, there for comparison) diverges
  // on a plant the search found or violates on a certificate plant.
  const eval::Verification& v = r.verification;
  for (size_t s = 0; s < a.gains.size(); ++s)
    for (const eval::VerifyCell& cell : v.cells[s])
      if (cell.cert_violations > 0 || std::isinf(cell.worst.back().value)) return 1;
  return 0;
}

int run_crosscheck(const Common& c, const CheckArgs& a) {
  app::CrosscheckOptions o;
  o.default_integrator = a.default_integrator;
  sim::Problem p;
  if (a.plants.empty()) {
    p = io::load_problem(c.problem);
  } else {  // the box's plants need the tuning sections
    const tune::TuneProblem tp = load_tune(c.problem);
    p = tp.sim;
    o.box = app::verify_plants(p, tp.eval.uncertainty, a.plants, a.set);
  }
  app::refuse_to_replace(a.out, {"crosscheck.md", "crosscheck.json"}, "a crosscheck", a.overwrite);
  if (!a.out.empty()) io::make_output_dir(a.out);
  const app::Crosscheck x = app::crosscheck(p, a.gains.front(), o);
  std::printf("%s", x.summary().c_str());
  if (!a.out.empty()) {
    io::write_file_atomic(a.out + "/crosscheck.md", x.markdown());
    io::write_file_atomic(a.out + "/crosscheck.json", x.json());
  }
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

/// The subcommands and the variables their options fill.
struct Commands {
  CLI::App* simulate = nullptr;
  CLI::App* check = nullptr;
  CLI::App* tune = nullptr;
  CLI::App* compare = nullptr;
  CLI::App* verify = nullptr;
  CLI::App* crosscheck = nullptr;
  CLI::App* plot = nullptr;
  CLI::App* bench = nullptr;
  Common common;
  std::vector<std::string> case_names;
  std::string mode, out_dir, plot_dir;
  TuneArgs tune_args;
  CheckArgs compare_args, verify_args, crosscheck_args;
  cli::BenchArgs bench_args;
};

void add_simulate_and_check(CLI::App& app, Commands& c) {
  c.simulate = app.add_subcommand("simulate", "Simulate a problem's cases; write CSV + summary");
  c.simulate->add_option("problem", c.common.problem, "problem file (YAML)")->required();
  c.simulate->add_option("--case", c.case_names, "case to run (repeatable; default all)");
  c.simulate->add_option("--gains", c.common.gains, "gain file (overrides the problem's gains)");
  c.simulate->add_option("--mode", c.mode, "continuous or sampled (default: the problem's)")
      ->check(CLI::IsMember({"continuous", "sampled"}));
  c.simulate->add_option("--out", c.out_dir, "output folder")->required();

  c.check = app.add_subcommand("check", "Check condition (21) for every case");
  c.check->add_option("problem", c.common.problem, "problem file (YAML)")->required();
  c.check->add_option("--gains", c.common.gains, "gain file (overrides the problem's gains)");
}

void add_tune(CLI::App& app, Commands& c) {
  CLI::App* t = c.tune =
      app.add_subcommand("tune", "Tune the SL design parameters; write gains + report");
  TuneArgs& a = c.tune_args;
  t->add_option("problem", c.common.problem, "problem file (YAML)")->required();
  t->add_option("--out", a.out, "output folder")->required();
  t->add_option("--optimizer", a.optimizers,
                "stage(s): nlopt:ALGORITHM or ceres (repeat for a pipeline)");
  t->add_option("--threads", a.threads, "parallel rollouts (default: all cores)");
  t->add_option("--seed", a.seed, "seed of the optimiser")->check(CLI::NonNegativeNumber);
  t->add_option("--max-evals", a.max_evals, "evaluations per stage")->check(CLI::PositiveNumber);
  t->add_option("--multistart", a.multistart, "starts of local stages")->check(CLI::PositiveNumber);
  t->add_option("--restarts", a.restarts,
                "seeded runs of the pipeline, the best on the held-out plants kept")
      ->check(CLI::PositiveNumber);
  t->add_flag("--per-case", a.per_case, "one gain set per case");
  t->add_flag("--resume", a.resume,
              "continue the tune recorded in DIR/journal.jsonl (same problem and options)");
  t->add_flag("--overwrite", a.overwrite,
              "replace the tune or front already in DIR (refused without it)")
      ->excludes("--resume");
  t->add_flag("--no-box", a.no_box,
              "a quick look: the verdict judges the validation plants alone, without the box "
              "search, the certificate and the neighbourhood of the gains");
  t->add_option("--node-name", a.node_name,
                "the ROS 2 node of gains.yaml (its top key; default sl_controller)");
  t->add_option("--front", a.front,
                "budgets, e.g. 1.0,1.05,1.1,1.2: one tune each (DIR/front.json)")
      ->delimiter(',');
  t->add_option("--front-of", a.front_of,
                "with --front: what the budgets are, peak (constraints.peak_u_relative, the "
                "default) or settled (constraints.settled_rms_relative)")
      ->check(CLI::IsMember({"peak", "settled"}))
      ->needs("--front");
  t->add_option("--from", a.from,
                "with --front: a finished tune (DIR of `sltune tune`, same problem and "
                "options), the front's point at the problem's own budget")
      ->needs("--front");
}

void add_compare_and_verify(CLI::App& app, Commands& c) {
  CheckArgs& ca = c.compare_args;
  c.compare =
      app.add_subcommand("compare", "Compare gain sets on the validation set and the true plant");
  c.compare->add_option("problem", c.common.problem, "problem file (YAML)")->required();
  c.compare->add_option("--gains", ca.gains, "gain file (repeatable)")->required();
  c.compare->add_flag("--paper", ca.paper, "also the problem's own (the paper's) gains");
  c.compare->add_option("--threads", ca.threads, "parallel rollouts (default: all cores)");
  c.compare->add_option("--out", ca.out, "also write compare.md and compare.json here");
  c.compare->add_flag("--overwrite", ca.overwrite, "replace a comparison already in --out");
  c.compare->add_flag("--tables", ca.tables, "print compare.md's tables, not the summary");

  CheckArgs& va = c.verify_args;
  eval::VerifyOptions& o = va.options;
  CLI::App* v = c.verify = app.add_subcommand(
      "verify", "Worst plant of the uncertainty box per gain set, and a scenario certificate");
  v->add_option("problem", c.common.problem, "problem file (YAML)")->required();
  v->add_option("--gains", va.gains, "gain file (repeatable; the last set is the reference)");
  v->add_flag("--paper", va.paper, "also the problem's own (the paper's) gains, the reference");
  v->add_option("--out", va.out, "also write verify.md and verify.json here");
  v->add_flag("--tables", va.tables, "print verify.md's tables, not the summary");
  v->add_flag("--overwrite", va.overwrite, "replace a verification already in --out");
  v->add_option("--points", o.search_points, "Sobol points of the search (after the box's corners)")
      ->check(CLI::NonNegativeNumber);
  v->add_option("--iterations", o.polish_iterations, "compass-search iterations per target")
      ->check(CLI::NonNegativeNumber);
  v->add_option("--epsilon", o.epsilon, "certificate: violation level (default 0.01)")
      ->check(CLI::Range(1e-9, 0.999999));
  v->add_option("--beta", o.beta, "certificate: 1 - confidence (default 1e-3)")
      ->check(CLI::Range(1e-300, 0.999999));
  v->add_option("--budget", o.budget,
                "certificate: peak |u_i| allowed, x the reference's worst case (default: "
                "peak_u_unseen, else peak_u_relative; without either no relative condition)")
      ->check(CLI::PositiveNumber);
  v->add_option("--seed", o.seed, "seed of the search and the certificate's plants");
  v->add_option("--threads", o.threads, "parallel rollouts (default: all cores)")
      ->check(CLI::NonNegativeNumber);

  CheckArgs& xa = c.crosscheck_args;
  CLI::App* x = c.crosscheck = app.add_subcommand(
      "crosscheck", "A gain file's controller run in MuJoCo beside sltune's run of the true plant");
  x->add_option("problem", c.common.problem, "problem file (YAML)")->required();
  x->add_option("--gains", xa.gains, "gain file (with its deployment metadata)")
      ->required()
      ->expected(1);
  x->add_option("--plants", xa.plants,
                "verify.json of this problem: its worst plants (sampled) run in MuJoCo too");
  x->add_option("--set", xa.set,
                "the gain set of --plants whose worst plants run (default: its first)");
  x->add_flag("--default-integrator", xa.default_integrator,
              "also run MuJoCo's default integrator (Euler) at the model's own timestep");
  x->add_option("--out", xa.out, "also write crosscheck.md and crosscheck.json here");
  x->add_flag("--overwrite", xa.overwrite, "replace a crosscheck already in --out");
}

void add_plot_and_bench(CLI::App& app, Commands& c) {
  c.plot = app.add_subcommand("plot", "Figures and report.md/html from the outputs in DIR");
  c.plot->add_option("dir", c.plot_dir, "folder with simulate/tune/compare outputs")->required();

  cli::BenchArgs& b = c.bench_args;
  c.bench = app.add_subcommand("bench", "Time rollouts, batches, gradients, threads and a tune");
  c.bench->add_option("problem", b.problem, "problem file (default: the shipped ppr_robust.yaml)");
  c.bench->add_option("--threads", b.threads, "threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  c.bench->add_flag("--json", b.json, "print one JSON object");
  c.bench->add_flag("--skip-tune", b.skip_tune, "leave out the default tune");
  c.bench->add_flag("--rollout-only", b.rollout_only,
                    "only case1_rollout_us and case1_rollout_us_batch (a few seconds)");
  c.bench->add_flag("--scaling", b.scaling, "also evaluations of 64..4096 plants, 35..140 s");
}

/// Runs the parsed subcommand; errors go to the caller.
int dispatch(Commands& c) {
  if (c.simulate->parsed()) return run_simulate(c.common, c.case_names, c.mode, c.out_dir);
  if (c.tune->parsed()) return run_tune(c.common, c.tune_args);
  if (c.compare->parsed()) return run_compare(c.common, c.compare_args);
  if (c.verify->parsed()) return run_verify(c.common, c.verify_args);
  if (c.crosscheck->parsed()) return run_crosscheck(c.common, c.crosscheck_args);
  if (c.plot->parsed()) return run_plot(c.plot_dir);
  if (c.bench->parsed()) {
    cli::BenchArgs& b = c.bench_args;
    if (b.problem.empty()) b.problem = shipped("ppr_robust.yaml");
    b.urdf_ppr = shipped("ppr_paper_urdf.yaml");
    b.urdf6 = shipped("ur5e_robust.yaml");
    b.urdf7 = shipped("panda_robust.yaml");
    return cli::run_bench(b);
  }
  return run_check(c.common);
}

}  // namespace

int main(int argc, char** argv) {
  const cluster::Session session(&argc, &argv);
  CLI::App app{"sltune: simulate and tune simple-learning robust tracking controllers"};
  app.require_subcommand(1);
  Commands c;
  add_simulate_and_check(app, c);
  add_tune(app, c);
  add_compare_and_verify(app, c);
  add_plot_and_bench(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app::leader() ? app.exit(e) : 0;
  } catch (const CLI::ParseError& e) {
    if (app::leader()) app.exit(e);
    return kBadInput;
  }
  // Under mpirun, only tune and compare share their work; rank 0 runs the others alone.
  if (!c.tune->parsed() && !c.compare->parsed()) {
    if (!app::leader()) return 0;
    cluster::go_local();
  }
  try {
    return dispatch(c);
  } catch (const cluster::RankFailure& e) {  // every rank knows of it: rank 0 tells
    if (app::leader())
      std::fprintf(stderr, "%s%s\n",
                   e.exit_code == cluster::kRankFailedExit ? "sltune: error: " : "", e.what());
    return e.exit_code;
  } catch (const ConfigError& e) {  // from the same inputs on every rank
    if (app::leader()) std::fprintf(stderr, "%s\n", e.what());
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

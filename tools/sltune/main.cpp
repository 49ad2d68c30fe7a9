// The sltune command line: parse arguments, call the library, map errors to exit codes
// (0 success, 1 a check failed, 2 bad input).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "sltune/sltune.hpp"

namespace {

using namespace sltune;

constexpr int kBadInput = 2;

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
  const std::vector<const sim::Scenario*> cases = io::select_cases(p, case_names);
  const sim::Mode mode = mode_name.empty() ? p.settings.mode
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

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw ConfigError(out_dir, "cannot create output folder: " + ec.message());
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
      std::printf(" %12.3e",
                  r.settled.samples && !r.diverged ? std::sqrt(r.settled.sum_sq(i) / r.settled.samples) : NAN);
    std::printf("%s\n", r.diverged ? "  DIVERGED" : "");
  }
  std::printf("wrote %zu CSV file(s) and summary.json to %s\n", runs.size(), out_dir.c_str());
  return 0;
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

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kBadInput;
  }
  try {
    if (sim_cmd->parsed()) return run_simulate(common, case_names, mode, out_dir);
    return run_check(common);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kBadInput;
  }
}

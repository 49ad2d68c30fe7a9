#include "sltune/io/tune_report.hpp"

#include <sstream>

#include "json_values.hpp"
#include "sltune/io/outputs.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

using nlohmann::ordered_json;
using D = control::Design<double>;

std::string sampling_text(const std::vector<eval::SampleSetSpec>& sets) {
  constexpr const char* kMethods[] = {"sobol", "latin_hypercube", "uniform", "corners"};
  std::vector<std::string> parts;
  for (const auto& set : sets) {
    std::ostringstream s;
    s << kMethods[static_cast<int>(set.method)];
    if (set.method != eval::Sampling::kCorners)
      s << " " << set.count << " (seed " << set.seed << ")";
    parts.push_back(s.str());
  }
  return parts.empty() ? "none" : detail::join(parts, " + ");
}

/// Design `i` of `r`: its gains, (21) margin, objective, constraints and history.
ordered_json result_json(const tune::TuneResult& r, size_t i) {
  using detail::json_number;
  const D& d = r.designs[i];
  const eval::Evaluation& e = r.evaluations[i];
  ordered_json x;
  x["case"] = r.case_names[i].empty() ? ordered_json(nullptr) : ordered_json(r.case_names[i]);
  x["design"] = detail::design_json(d);
  x["condition21_margin"] = control::condition21_margin(d, d.k1_0, d.k2_0);
  x["objective"] = json_number(r.objectives[i]);
  ordered_json cons;
  for (size_t k = 0; k < e.constraints.size(); ++k)
    cons[e.constraint_names[k]] = json_number(e.constraints[k]);
  x["constraints"] = cons;
  x["training_diverged"] = e.diverged;
  x["case_mode_cost"] = e.case_mode_cost;
  ordered_json hist = ordered_json::array();
  for (const auto& h : r.history[i])
    hist.push_back({{"eval", h.eval},
                    {"stage", r.stages[h.stage]},
                    {"value", json_number(h.value)},
                    {"violation", json_number(h.violation)},
                    {"best", json_number(h.best)},
                    {"feasible", h.feasible}});
  x["history"] = hist;
  return x;
}

}  // namespace

std::string tune_report_json(const tune::TuneProblem& problem, const tune::TuneOptions& o,
                             const tune::TuneResult& r) {
  ordered_json j;
  j["problem"] = problem.sim.name;
  j["description"] = problem.description;
  j["problem_file"] = problem.sim.source;
  j["optimizer"] = {
      {"stages", o.stages},     {"max_evals", o.max_evals}, {"multistart", o.multistart},
      {"xtol_rel", o.xtol_rel}, {"ftol_rel", o.ftol_rel},   {"time_limit", o.time_limit},
      {"seed", o.seed},         {"per_case", o.per_case}};
  const auto& u = problem.eval.uncertainty;
  j["training"] = sampling_text(u.training);
  j["validation"] = sampling_text(u.validation);
  j["aggregate"] = problem.eval.objective.aggregation.text();
  j["normalise"] = problem.eval.objective.normalise_by_reference ? "problem_gains" : "reference";
  std::vector<std::string> modes;
  for (sim::Mode m : problem.eval.objective.modes) modes.emplace_back(sim::to_string(m));
  j["modes"] = modes;
  j["evaluations"] = r.evals;
  j["seconds"] = r.seconds;
  j["interrupted"] = r.interrupted;
  j["feasible"] = r.feasible();
  j["constraint_tolerance"] = tune::kFeasibilityTolerance;
  j["terminations"] = r.terminations;
  ordered_json results = ordered_json::array();
  for (size_t i = 0; i < r.designs.size(); ++i) results.push_back(result_json(r, i));
  j["results"] = results;
  j["condition21_slice"] = {{"file", "condition21_slice.csv"},
                            {"axes", {"alpha_d", "k1d"}},
                            {"at", detail::design_json(r.designs.front())}};
  return j.dump(2) + "\n";
}

std::string condition21_slice_csv(const tune::Condition21Slice& slice) {
  std::string s = "alpha_d,k1d,margin\n";
  const size_t n = slice.k1d.size();
  for (size_t i = 0; i < slice.alpha_d.size(); ++i)
    for (size_t j = 0; j < n; ++j)
      s += format_number(slice.alpha_d[i]) + "," + format_number(slice.k1d[j]) + "," +
           format_number(slice.margin[i * n + j]) + "\n";
  return s;
}

std::string tune_report_markdown(const tune::TuneProblem& problem, const tune::TuneOptions& o,
                                 const tune::TuneResult& r) {
  std::ostringstream s;
  const auto& u = problem.eval.uncertainty;
  s << "# Tuning report: " << problem.sim.name << "\n\n";
  if (!problem.description.empty()) s << problem.description << "\n\n";
  s << "- problem file: `" << problem.sim.source << "`\n";
  s << "- optimiser: " << detail::join(o.stages, " -> ") << ", " << o.max_evals
    << " evaluations per stage, seed " << o.seed
    << (o.multistart > 1 ? ", " + std::to_string(o.multistart) + " starts" : "") << "\n";
  s << "- training plants: " << sampling_text(u.training);
  for (const auto& n : u.include_names) s << " + " << n;
  s << "; validation plants: " << sampling_text(u.validation) << "\n";
  s << "- objective: " << problem.eval.objective.aggregation.text() << " over plants, modes:";
  for (sim::Mode m : problem.eval.objective.modes) s << " " << sim::to_string(m);
  s << (problem.eval.objective.normalise_by_reference
            ? "; each case's cost is relative to the problem's own gains (1 = as good)"
            : "; each case's cost is relative to a robot that never moves (1)")
    << "\n";
  s << "- result: " << r.brief() << "\n\n";
  for (size_t i = 0; i < r.designs.size(); ++i) {
    s << "## "
      << (r.case_names[i].empty() ? "Tuned gains (one set for every case)"
                                  : "Tuned gains for " + r.case_names[i])
      << "\n\n| parameter |";
    for (const auto& c : problem.sim.cases)
      if (r.case_names[i].empty() || c.name == r.case_names[i])
        s << " problem (" << c.name << ") |";
    s << " tuned |\n|---|";
    for (const auto& c : problem.sim.cases)
      if (r.case_names[i].empty() || c.name == r.case_names[i]) s << "---|";
    s << "---|\n";
    for (int k = 0; k < D::kSize; ++k) {
      s << "| " << D::kNames[k] << " |";
      for (const auto& c : problem.sim.cases)
        if (r.case_names[i].empty() || c.name == r.case_names[i])
          s << " " << detail::short_number(c.design[k]) << " |";
      s << " " << detail::short_number(r.designs[i][k]) << " |\n";
    }
    const D& d = r.designs[i];
    s << "\nCondition (21) margin at the initial gains: "
      << detail::short_number(control::condition21_margin(d, d.k1_0, d.k2_0))
      << ". Training objective " << detail::short_number(r.objectives[i]) << ", "
      << r.evaluations[i].diverged << " diverged training rollouts.\n\n";
    const eval::Evaluation& e = r.evaluations[i];
    s << "| constraint (<= 0 when met) | value |\n|---|---|\n";
    for (size_t k = 0; k < e.constraints.size(); ++k)
      s << "| " << e.constraint_names[k] << " | " << detail::short_number(e.constraints[k])
        << " |\n";
    s << "\n";
  }
  s << "Stages ended: ";
  for (size_t k = 0; k < r.terminations.size(); ++k) s << (k ? "; " : "") << r.terminations[k];
  s << "\n";
  return s.str();
}

}  // namespace sltune::io

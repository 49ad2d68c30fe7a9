#include "sltune/io/report.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sltune/io/outputs.hpp"

namespace sltune::io {
namespace {

using nlohmann::ordered_json;
using D = control::Design<double>;

ordered_json num(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

ordered_json design_json(const D& d) {
  ordered_json j;
  for (int k = 0; k < D::kSize; ++k) j[std::string(D::kNames[k])] = d[k];
  return j;
}

std::string g(double x, int digits = 4) {
  if (std::isnan(x)) return "–";
  if (std::isinf(x)) return "never";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string sampling_text(const std::vector<eval::SampleSetSpec>& sets) {
  std::string s;
  for (const auto& set : sets) {
    if (!s.empty()) s += " + ";
    switch (set.method) {
      case eval::Sampling::kSobol: s += "sobol"; break;
      case eval::Sampling::kLatinHypercube: s += "latin_hypercube"; break;
      case eval::Sampling::kUniform: s += "uniform"; break;
      case eval::Sampling::kCorners: s += "corners"; break;
    }
    if (set.method != eval::Sampling::kCorners)
      s += " " + std::to_string(set.count) + " (seed " + std::to_string(set.seed) + ")";
  }
  return s.empty() ? "none" : s;
}

std::string stages_text(const tune::TuneOptions& o) {
  std::string s;
  for (const auto& st : o.stages) s += (s.empty() ? "" : " -> ") + st;
  return s;
}

}  // namespace

GainSet gains_from_result(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                          const tune::TuneResult& result) {
  GainSet g;
  if (options.per_case)
    for (size_t i = 0; i < result.designs.size(); ++i) g.per_case[result.case_names[i]] = result.designs[i];
  else
    g.all = result.designs.front();
  g.metadata["problem"] = problem.sim.name;
  g.metadata["problem_file"] = problem.sim.source;
  g.metadata["optimizer"] = stages_text(options);
  g.metadata["seed"] = std::to_string(options.seed);
  std::string obj, margin;
  for (size_t i = 0; i < result.designs.size(); ++i) {
    const D& d = result.designs[i];
    obj += (i ? " " : "") + format_number(result.objectives[i]);
    margin += (i ? " " : "") + format_number(control::condition21_margin(d, d.k1_0, d.k2_0));
  }
  g.metadata["objective"] = obj;
  g.metadata["condition21_margin"] = margin;
  g.metadata["feasible"] = result.feasible() ? "true" : "false";
  return g;
}

std::string tune_report_json(const tune::TuneProblem& problem, const tune::TuneOptions& o,
                             const tune::TuneResult& r) {
  ordered_json j;
  j["problem"] = problem.sim.name;
  j["problem_file"] = problem.sim.source;
  ordered_json opt;
  opt["stages"] = o.stages;
  opt["max_evals"] = o.max_evals;
  opt["multistart"] = o.multistart;
  opt["xtol_rel"] = o.xtol_rel;
  opt["ftol_rel"] = o.ftol_rel;
  opt["time_limit"] = o.time_limit;
  opt["seed"] = o.seed;
  opt["per_case"] = o.per_case;
  j["optimizer"] = opt;
  const auto& u = problem.eval.uncertainty;
  j["training"] = sampling_text(u.training);
  j["validation"] = sampling_text(u.validation);
  j["aggregate"] = problem.eval.objective.aggregation.text();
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
  for (size_t i = 0; i < r.designs.size(); ++i) {
    ordered_json x;
    x["case"] = r.case_names[i].empty() ? ordered_json(nullptr) : ordered_json(r.case_names[i]);
    x["design"] = design_json(r.designs[i]);
    const D& d = r.designs[i];
    x["condition21_margin"] = control::condition21_margin(d, d.k1_0, d.k2_0);
    x["objective"] = num(r.objectives[i]);
    const eval::Evaluation& e = r.evaluations[i];
    ordered_json cons;
    for (size_t k = 0; k < e.constraints.size(); ++k) cons[e.constraint_names[k]] = num(e.constraints[k]);
    x["constraints"] = cons;
    x["training_diverged"] = e.diverged;
    x["case_mode_cost"] = e.case_mode_cost;
    ordered_json hist = ordered_json::array();
    for (const auto& h : r.history[i])
      hist.push_back({{"eval", h.eval}, {"stage", r.stages[h.stage]}, {"value", num(h.value)},
                      {"violation", num(h.violation)}, {"best", num(h.best)},
                      {"feasible", h.feasible}});
    x["history"] = hist;
    results.push_back(x);
  }
  j["results"] = results;
  j["condition21_slice"] = {{"file", "condition21_slice.csv"},
                            {"axes", {"alpha_d", "k1d"}},
                            {"at", design_json(r.designs.front())}};
  return j.dump(2) + "\n";
}

std::string condition21_slice_csv(const tune::TuneProblem& problem, const D& at, int n) {
  const auto& sp = problem.space;
  auto range = [&](int k) {
    const auto& p = sp.p[k];
    const double v = at[k];
    if (p.fixed) return v > 0 ? std::pair{v / 10, v * 10} : std::pair{1e-3, 1.0};
    return std::pair{p.lo > 0 ? p.lo : p.hi * 1e-3, p.hi};
  };
  const auto [alo, ahi] = range(4);
  const auto [klo, khi] = range(0);
  std::string s = "alpha_d,k1d,margin\n";
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      D d = at;
      d.alpha_d = alo * std::pow(ahi / alo, i / (n - 1.0));
      d.k1d = klo * std::pow(khi / klo, j / (n - 1.0));
      s += format_number(d.alpha_d) + "," + format_number(d.k1d) + "," +
           format_number(control::condition21_margin(d, d.k1_0, d.k2_0)) + "\n";
    }
  return s;
}

std::string tune_report_markdown(const tune::TuneProblem& problem, const tune::TuneOptions& o,
                                 const tune::TuneResult& r) {
  std::ostringstream s;
  const auto& u = problem.eval.uncertainty;
  s << "# Tuning report: " << problem.sim.name << "\n\n";
  s << "- problem file: `" << problem.sim.source << "`\n";
  s << "- optimiser: " << stages_text(o) << ", " << o.max_evals << " evaluations per stage, seed "
    << o.seed << (o.multistart > 1 ? ", " + std::to_string(o.multistart) + " starts" : "") << "\n";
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
    s << "## " << (r.case_names[i].empty() ? "Tuned gains (one set for every case)" : "Tuned gains for " + r.case_names[i])
      << "\n\n| parameter |";
    for (const auto& c : problem.sim.cases)
      if (r.case_names[i].empty() || c.name == r.case_names[i]) s << " problem (" << c.name << ") |";
    s << " tuned |\n|---|";
    for (const auto& c : problem.sim.cases)
      if (r.case_names[i].empty() || c.name == r.case_names[i]) s << "---|";
    s << "---|\n";
    for (int k = 0; k < D::kSize; ++k) {
      s << "| " << D::kNames[k] << " |";
      for (const auto& c : problem.sim.cases)
        if (r.case_names[i].empty() || c.name == r.case_names[i]) s << " " << g(c.design[k]) << " |";
      s << " " << g(r.designs[i][k]) << " |\n";
    }
    const D& d = r.designs[i];
    s << "\nCondition (21) margin at the initial gains: " << g(control::condition21_margin(d, d.k1_0, d.k2_0))
      << ". Training objective " << g(r.objectives[i]) << ", " << r.evaluations[i].diverged
      << " diverged training rollouts.\n\n";
    const eval::Evaluation& e = r.evaluations[i];
    s << "| constraint (<= 0 when met) | value |\n|---|---|\n";
    for (size_t k = 0; k < e.constraints.size(); ++k)
      s << "| " << e.constraint_names[k] << " | " << g(e.constraints[k]) << " |\n";
    s << "\n";
  }
  s << "Stages ended: ";
  for (size_t k = 0; k < r.terminations.size(); ++k) s << (k ? "; " : "") << r.terminations[k];
  s << "\n";
  return s.str();
}

std::string comparison_json(const std::vector<eval::Comparison>& cmps) {
  ordered_json all = ordered_json::array();
  for (const auto& c : cmps) {
    ordered_json j;
    j["plant_set"] = c.plant_set;
    j["plants"] = c.plants;
    j["sets"] = c.sets;
    j["coordinates"] = c.coordinates;
    j["recovery_tolerance"] = c.recovery_tolerance;
    ordered_json gains = ordered_json::object();
    for (size_t k = 0; k < c.sets.size(); ++k) {
      ordered_json per = ordered_json::object();
      for (size_t ci = 0; ci < c.cases.size(); ++ci) per[c.cases[ci]] = design_json(c.gains[k][ci]);
      gains[c.sets[k]] = per;
    }
    j["gains"] = gains;
    ordered_json dom = ordered_json::array();
    const int ref = static_cast<int>(c.sets.size()) - 1;
    for (int a = 0; a < ref; ++a) {
      ordered_json rows = ordered_json::array();
      const auto verdict = eval::dominance(c, a, ref);
      for (const auto& d : verdict) {
        ordered_json peak;
        for (size_t i = 0; i < d.peak_ratio.size(); ++i) peak[c.coordinates[i]] = num(d.peak_ratio[i]);
        rows.push_back({{"case", c.cases[d.case_index]}, {"mode", c.modes[d.mode_index]},
                        {"diverged", d.diverged}, {"diverged_reference", d.diverged_reference},
                        {"ise_ratio", num(d.ise_ratio)}, {"peak_abs_u_ratio", peak},
                        {"dominates", d.dominates()}});
      }
      dom.push_back({{"set", c.sets[a]}, {"reference", c.sets[ref]},
                     {"dominates_everywhere", eval::dominates_everywhere(verdict)},
                     {"per_case_mode", rows}});
    }
    j["dominance"] = dom;
    ordered_json rows = ordered_json::array();
    for (size_t ci = 0; ci < c.cases.size(); ++ci)
      for (size_t m = 0; m < c.modes.size(); ++m) {
        ordered_json row;
        row["case"] = c.cases[ci];
        row["mode"] = c.modes[m];
        row["common_plants"] = c.common[ci * c.modes.size() + m];
        ordered_json sets = ordered_json::object();
        for (size_t s = 0; s < c.sets.size(); ++s) {
          const auto& cell = c.at(static_cast<int>(s), static_cast<int>(ci), static_cast<int>(m));
          ordered_json x;
          x["diverged"] = cell.diverged;
          x["ise_mean"] = num(cell.ise_mean);
          x["ise_worst"] = num(cell.ise_worst);
          auto per = [&](const std::vector<double>& v) {
            ordered_json o;
            for (size_t i = 0; i < v.size(); ++i) o[c.coordinates[i]] = num(v[i]);
            return o;
          };
          x["rms_settled"] = per(cell.rms_settled);
          x["max_settled"] = per(cell.max_settled);
          x["peak_abs_u"] = per(cell.peak_u);
          if (cell.has_pulse) {
            x["pulse_peak_mean"] = num(cell.pulse_peak_mean);
            x["pulse_peak_worst"] = num(cell.pulse_peak_worst);
            x["recovery_mean"] = num(cell.recovery_mean);
            x["recovery_worst"] = num(cell.recovery_worst);
          }
          x["condition21_margin_min"] = num(cell.margin_min);
          ordered_json ise = ordered_json::array();
          for (double v : cell.ise_per_plant) ise.push_back(num(v));
          x["ise_per_plant"] = ise;
          sets[c.sets[s]] = x;
        }
        row["sets"] = sets;
        rows.push_back(row);
      }
    j["rows"] = rows;
    all.push_back(j);
  }
  return all.dump(2) + "\n";
}

std::string comparison_markdown(const std::vector<eval::Comparison>& cmps) {
  std::ostringstream s;
  for (const auto& c : cmps) {
    s << "## " << c.plant_set << " (" << c.plants << (c.plants == 1 ? " plant" : " plants") << ")\n\n";
    std::string coords;
    for (const auto& n : c.coordinates) coords += (coords.empty() ? "" : "/") + n;
    const int ref = static_cast<int>(c.sets.size()) - 1;
    for (int a = 0; a < ref; ++a) {
      const std::string& na = c.sets[a];
      const std::string& nb = c.sets[ref];
      s << "### " << na << " against " << nb << "\n\n| case, mode | diverged | mean ISE ratio | "
        << "peak \\|u\\| ratio (" << coords << ") | " << na << " dominates |\n|---|---|---|---|---|\n";
      const auto verdict = eval::dominance(c, a, ref);
      for (const auto& d : verdict) {
        std::string peaks;
        for (double r : d.peak_ratio) peaks += (peaks.empty() ? "" : " / ") + g(r, 4);
        s << "| " << c.cases[d.case_index] << ", " << c.modes[d.mode_index] << " | " << d.diverged
          << " / " << d.diverged_reference << " | " << g(d.ise_ratio, 4) << " | " << peaks << " | "
          << (d.dominates() ? "yes" : "no") << " |\n";
      }
      s << "\n" << na << (eval::dominates_everywhere(verdict) ? " dominates " : " does not dominate ") << nb
        << " in every case and mode (no divergence, lower mean ISE, no higher peak |u| on any "
           "coordinate; ratios over the plants where every set converges).\n\n";
    }
    for (size_t ci = 0; ci < c.cases.size(); ++ci)
      for (size_t m = 0; m < c.modes.size(); ++m) {
        const int common = c.common[ci * c.modes.size() + m];
        s << "### " << c.cases[ci] << ", " << c.modes[m] << " (ISE and errors over the " << common
          << " plants where every set converges)\n\n| metric |";
        for (const auto& n : c.sets) s << " " << n << " |";
        s << "\n|---|";
        for (size_t k = 0; k < c.sets.size(); ++k) s << "---|";
        s << "\n";
        auto row = [&](const std::string& name, auto value) {
          s << "| " << name << " |";
          for (size_t k = 0; k < c.sets.size(); ++k)
            s << " " << value(c.at(static_cast<int>(k), static_cast<int>(ci), static_cast<int>(m))) << " |";
          s << "\n";
        };
        auto triple = [&](const std::vector<double>& v) {
          std::string t;
          for (double x : v) t += (t.empty() ? "" : " / ") + g(x, 3);
          return t;
        };
        row("diverged plants", [&](const auto& x) { return std::to_string(x.diverged); });
        row("ISE mean", [&](const auto& x) { return g(x.ise_mean); });
        row("ISE worst", [&](const auto& x) { return g(x.ise_worst); });
        row("RMS e settled (" + coords + ")", [&](const auto& x) { return triple(x.rms_settled); });
        row("max \\|e\\| settled (" + coords + ")", [&](const auto& x) { return triple(x.max_settled); });
        row("peak \\|u\\| (" + coords + ")", [&](const auto& x) { return triple(x.peak_u); });
        if (c.at(0, static_cast<int>(ci), static_cast<int>(m)).has_pulse) {
          row("pulse: peak \\|e\\| mean / worst", [&](const auto& x) {
            return g(x.pulse_peak_mean, 3) + " / " + g(x.pulse_peak_worst, 3);
          });
          row("pulse: recovery s mean / worst", [&](const auto& x) {
            return g(x.recovery_mean, 3) + " / " + g(x.recovery_worst, 3);
          });
        }
        row("min (21) margin", [&](const auto& x) { return g(x.margin_min); });
        s << "\n";
      }
  }
  return s.str();
}

}  // namespace sltune::io

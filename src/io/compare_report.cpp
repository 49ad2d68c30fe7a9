#include "sltune/io/compare_report.hpp"

#include <cmath>
#include <sstream>

#include "json_values.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

using detail::json_number;
using detail::per_coordinate;
using detail::short_number;
using nlohmann::ordered_json;

/// The numbers of `v` with `digits` significant digits, " / " between them.
std::string numbers(const std::vector<double>& v, int digits) {
  std::vector<std::string> t;
  for (double x : v) t.push_back(short_number(x, digits));
  return detail::join(t, " / ");
}

/// Per set and case the design and its condition (21) margin at (k1_0, k2_0).
void gains_json(const eval::Comparison& c, ordered_json& j) {
  ordered_json gains = ordered_json::object(), margins = ordered_json::object();
  for (size_t k = 0; k < c.sets.size(); ++k) {
    ordered_json per = ordered_json::object(), margin = ordered_json::object();
    for (size_t ci = 0; ci < c.cases.size(); ++ci) {
      const control::Design<double>& d = c.gains[k][ci];
      per[c.cases[ci]] = detail::design_json(d);
      margin[c.cases[ci]] = json_number(control::condition21_margin(d, d.k1_0, d.k2_0));
    }
    gains[c.sets[k]] = per;
    margins[c.sets[k]] = margin;
  }
  j["gains"] = gains;
  j["condition21_margin"] = margins;
}

/// Every set against the last one (the reference), per (case, mode).
ordered_json dominance_json(const eval::Comparison& c) {
  ordered_json dom = ordered_json::array();
  const int ref = static_cast<int>(c.sets.size()) - 1;
  for (int a = 0; a < ref; ++a) {
    ordered_json rows = ordered_json::array();
    const auto verdict = eval::dominance(c, a, ref);
    auto ci = [](const eval::Interval& i) {
      return ordered_json::array({json_number(i.lo), json_number(i.hi)});
    };
    for (const auto& d : verdict) {
      ordered_json peak_ci = ordered_json::object();
      for (size_t i = 0; i < c.coordinates.size(); ++i)
        peak_ci[c.coordinates[i]] = ci(d.peak_ci[i]);
      rows.push_back({{"case", c.cases[d.case_index]},
                      {"mode", c.modes[d.mode_index]},
                      {"diverged", d.diverged},
                      {"diverged_reference", d.diverged_reference},
                      {"ise_ratio", json_number(d.ise_ratio)},
                      {"ise_ratio_ci95", ci(d.ise_ci)},
                      {"worst_ise_ratio", json_number(d.worst_ratio)},
                      {"worst_ise_ratio_ci95", ci(d.worst_ci)},
                      {"rms_settled_ratio", json_number(d.rms_ratio)},
                      {"rms_settled_ratio_ci95", ci(d.rms_ci)},
                      {"peak_abs_u_ratio", per_coordinate(c.coordinates, d.peak_ratio)},
                      {"peak_abs_u_ratio_ci95", peak_ci},
                      {"dominates", d.dominates()}});
    }
    dom.push_back({{"set", c.sets[a]},
                   {"reference", c.sets[ref]},
                   {"dominates_everywhere", eval::dominates_everywhere(verdict)},
                   {"per_case_mode", rows}});
  }
  return dom;
}

ordered_json cell_json(const eval::Comparison& c, const eval::CompareCell& cell) {
  ordered_json x;
  x["diverged"] = cell.diverged;
  x["ise_mean"] = json_number(cell.ise_mean);
  x["ise_worst"] = json_number(cell.ise_worst);
  x["rms_settled"] = per_coordinate(c.coordinates, cell.rms_settled);
  x["max_settled"] = per_coordinate(c.coordinates, cell.max_settled);
  x["peak_abs_u"] = per_coordinate(c.coordinates, cell.peak_u);
  if (cell.has_pulse) {
    x["pulse_peak_mean"] = json_number(cell.pulse_peak_mean);
    x["pulse_peak_worst"] = json_number(cell.pulse_peak_worst);
    x["recovery_mean"] = json_number(cell.recovery_mean);
    x["recovery_worst"] = json_number(cell.recovery_worst);
  }
  x["condition21_margin_min"] = json_number(cell.margin_min);
  if (!cell.joint_excursion.empty())
    x["joint_limit_excursion"] = per_coordinate(c.coordinates, cell.joint_excursion);
  if (!cell.speed_excess.empty())
    x["velocity_over_limit"] = per_coordinate(c.coordinates, cell.speed_excess);
  ordered_json ise = ordered_json::array();
  for (double v : cell.ise_per_plant) ise.push_back(json_number(v));
  x["ise_per_plant"] = ise;
  return x;
}

ordered_json rows_json(const eval::Comparison& c) {
  ordered_json rows = ordered_json::array();
  for (size_t ci = 0; ci < c.cases.size(); ++ci)
    for (size_t m = 0; m < c.modes.size(); ++m) {
      ordered_json row;
      row["case"] = c.cases[ci];
      row["mode"] = c.modes[m];
      row["common_plants"] = c.common[ci * c.modes.size() + m];
      ordered_json sets = ordered_json::object();
      for (size_t s = 0; s < c.sets.size(); ++s)
        sets[c.sets[s]] =
            cell_json(c, c.at(static_cast<int>(s), static_cast<int>(ci), static_cast<int>(m)));
      row["sets"] = sets;
      rows.push_back(row);
    }
  return rows;
}

/// A ratio and, over more than one plant, its 95 % interval: "0.852 [0.843, 0.861]".
std::string with_interval(double v, const eval::Interval& i, int common) {
  std::string t = short_number(v, 3);
  if (common > 1 && std::isfinite(i.lo))
    t += " [" + short_number(i.lo, 3) + ", " + short_number(i.hi, 3) + "]";
  return t;
}

void verdict_markdown(const eval::Comparison& c, const std::string& coords, std::ostream& s) {
  const int ref = static_cast<int>(c.sets.size()) - 1;
  for (int a = 0; a < ref; ++a) {
    const std::string& na = c.sets[a];
    const std::string& nb = c.sets[ref];
    s << "### " << na << " against " << nb << "\n\n| case, mode | diverged | mean ISE ratio | "
      << "worst-plant ISE ratio | settled RMS ratio | peak \\|u\\| ratio (" << coords << ") | "
      << na << " dominates |\n|---|---|---|---|---|---|---|\n";
    const auto verdict = eval::dominance(c, a, ref);
    for (const auto& d : verdict) {
      const int common = c.common[d.case_index * c.modes.size() + d.mode_index];
      s << "| " << c.cases[d.case_index] << ", " << c.modes[d.mode_index] << " | " << d.diverged
        << " / " << d.diverged_reference << " | " << with_interval(d.ise_ratio, d.ise_ci, common)
        << " | " << with_interval(d.worst_ratio, d.worst_ci, common) << " | "
        << with_interval(d.rms_ratio, d.rms_ci, common) << " | " << numbers(d.peak_ratio, 4)
        << " | " << (d.dominates() ? "yes" : "no") << " |\n";
    }
    s << "\n"
      << na << (eval::dominates_everywhere(verdict) ? " dominates " : " does not dominate ") << nb
      << " in every case and mode (no divergence, lower mean ISE, no higher peak |u| on any "
         "coordinate). Ratios are "
      << na << " over " << nb
      << " on the plants where every set "
         "converges, in brackets their 95 % interval (paired bootstrap over those plants, 2000 "
         "resamples, seeded).\n\n";
  }
}

void metrics_markdown(const eval::Comparison& c, int ci, int m, const std::string& coords,
                      std::ostream& s) {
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
      s << " " << value(c.at(static_cast<int>(k), ci, m)) << " |";
    s << "\n";
  };
  using Cell = eval::CompareCell;
  row("diverged plants", [](const Cell& x) { return std::to_string(x.diverged); });
  row("ISE mean", [](const Cell& x) { return short_number(x.ise_mean); });
  row("ISE worst", [](const Cell& x) { return short_number(x.ise_worst); });
  row("RMS e settled (" + coords + ")", [](const Cell& x) { return numbers(x.rms_settled, 3); });
  row("max \\|e\\| settled (" + coords + ")",
      [](const Cell& x) { return numbers(x.max_settled, 3); });
  row("peak \\|u\\| (" + coords + ")", [](const Cell& x) { return numbers(x.peak_u, 3); });
  if (c.at(0, ci, m).has_pulse) {
    row("pulse: peak \\|e\\| mean / worst", [](const Cell& x) {
      return numbers({x.pulse_peak_mean, x.pulse_peak_worst}, 3);
    });
    row("pulse: recovery s mean / worst", [](const Cell& x) {
      return numbers({x.recovery_mean, x.recovery_worst}, 3);
    });
  }
  row("min (21) margin", [](const Cell& x) { return short_number(x.margin_min); });
  if (!c.at(0, ci, m).joint_excursion.empty())
    row("largest joint-limit excursion, rad or m (" + coords + "; < 0: inside)",
        [](const Cell& x) { return numbers(x.joint_excursion, 3); });
  if (!c.at(0, ci, m).speed_excess.empty())
    row("largest speed over the velocity limit, minus 1 (" + coords + "; -0.2: 20 % under it)",
        [](const Cell& x) { return numbers(x.speed_excess, 3); });
  s << "\n";
}

}  // namespace

std::string comparison_json(const std::vector<eval::Comparison>& cmps) {
  ordered_json all = ordered_json::array();
  for (const auto& c : cmps) {
    ordered_json j;
    j["plant_set"] = c.plant_set;
    j["plants"] = c.plants;
    j["sets"] = c.sets;
    j["cases"] = c.cases;
    j["modes"] = c.modes;
    j["coordinates"] = c.coordinates;
    j["recovery_tolerance"] = c.recovery_tolerance;
    gains_json(c, j);
    j["dominance"] = dominance_json(c);
    j["rows"] = rows_json(c);
    all.push_back(j);
  }
  return all.dump(2) + "\n";
}

std::string comparison_markdown(const std::vector<eval::Comparison>& cmps) {
  std::ostringstream s;
  for (const auto& c : cmps) {
    s << "## " << c.plant_set << " (" << c.plants << (c.plants == 1 ? " plant" : " plants")
      << ")\n\n";
    const std::string coords = detail::join(c.coordinates, "/");
    verdict_markdown(c, coords, s);
    for (int ci = 0; ci < static_cast<int>(c.cases.size()); ++ci)
      for (int m = 0; m < static_cast<int>(c.modes.size()); ++m)
        metrics_markdown(c, ci, m, coords, s);
  }
  return s.str();
}

std::string comparison_summary(const std::vector<eval::Comparison>& cmps) {
  std::ostringstream s;
  for (const auto& c : cmps) {
    const int ref = static_cast<int>(c.sets.size()) - 1;
    for (int a = 0; a < ref; ++a) {
      const auto sum = eval::summarise(eval::dominance(c, a, ref, 0));
      s << c.sets[a] << " against " << c.sets[ref] << ", " << c.plant_set << " (" << c.plants
        << (c.plants == 1 ? " plant" : " plants")
        << "): mean ISE ratio <= " << short_number(sum.ise_ratio_max, 3)
        << ", worst plant <= " << short_number(sum.worst_ratio_max, 3)
        << ", peak |u| <= " << short_number(sum.peak_ratio_max, 3) << "x, " << sum.diverged
        << " diverged\n";
    }
  }
  return s.str();
}

}  // namespace sltune::io

#include "sltune/io/verify_report.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "json_values.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

using detail::json_number;
using detail::short_number;
using nlohmann::ordered_json;

/// The worst value of a target for people: "diverges" for +inf, "diverges everywhere" for the
/// -inf of a set that converges on no plant searched.
std::string value_text(double x) {
  if (x == INFINITY) return "diverges";
  if (x == -INFINITY) return "diverges everywhere";
  return short_number(x, 4);
}

/// a / b of two worst cases, NaN where either diverges.
double worst_ratio(double a, double b) {
  return std::isfinite(a) && std::isfinite(b) && b != 0 ? a / b : NAN;
}

/// What the global stage of the search ran: "the box's 32 corners and 1024 Sobol points", or
/// "1024 Sobol points; no corners: 24 dimensions, more than 10".
std::string search_text(const eval::Verification& v) {
  const std::string sobol = std::to_string(v.options.search_points) + " Sobol points";
  if (v.corner_plants > 0)
    return "the box's " + std::to_string(v.corner_plants) + " corners and " + sobol;
  return sobol + "; no corners: " + std::to_string(v.parameters.size()) +
         " dimensions, more than " + std::to_string(eval::kMaxCornerDims);
}

/// The coordinates with an absolute limit: "x 300, theta 50".
std::string limits_text(const eval::Verification& v) {
  std::vector<std::string> t;
  for (size_t i = 0; i < v.peak_limit.size(); ++i)
    if (v.peak_limit[i] > 0) t.push_back(v.coordinates[i] + " " + short_number(v.peak_limit[i], 4));
  return detail::join(t);
}

/// The certificate's conditions, as verify.json names them: "divergence", then "absolute_peak"
/// with absolute limits, "relative_peak" with a relative budget, "joint_limits" with joint or
/// velocity limits.
std::vector<std::string> conditions(const eval::Verification& v) {
  std::vector<std::string> c{"divergence"};
  if (!limits_text(v).empty()) c.emplace_back("absolute_peak");
  if (v.budget > 0) c.emplace_back("relative_peak");
  if (v.joint_limits) c.emplace_back("joint_limits");
  return c;
}

}  // namespace

std::string box_point_text(const eval::Verification& v, const eval::BoxPoint& p,
                           const std::string& sep) {
  constexpr size_t kMaxShown = 6;
  const size_t n = v.parameters.size();
  std::vector<size_t> order;
  std::vector<double> off(n, 0.0);
  for (size_t j = 0; j < n; ++j) {
    if (j >= v.nominal.size())
      off[j] = 1;  // a verification made without the model's values: in the box's order
    else if (v.upper[j] > v.lower[j])
      off[j] = std::abs(p.values[j] - v.nominal[j]) / (v.upper[j] - v.lower[j]);
    if (n <= kMaxShown || off[j] > 0) order.push_back(j);
  }
  if (n > kMaxShown)
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return off[a] > off[b]; });
  std::vector<std::string> t;
  for (size_t k = 0; k < order.size() && k < kMaxShown; ++k)
    t.push_back(v.parameters[order[k]] + sep + short_number(p.values[order[k]], 4));
  if (order.size() > kMaxShown)
    t.push_back("and " + std::to_string(order.size() - kMaxShown) + " more off nominal");
  if (t.empty()) return "the nominal model";
  return detail::join(t, ", ");
}

std::string verification_json(const eval::Verification& v) {
  ordered_json j;
  j["sets"] = v.sets;
  j["reference"] = v.sets.back();
  j["cases"] = v.cases;
  j["modes"] = v.modes;
  j["coordinates"] = v.coordinates;
  ordered_json box = ordered_json::array();
  for (size_t k = 0; k < v.parameters.size(); ++k)
    box.push_back({{"name", v.parameters[k]}, {"min", v.lower[k]}, {"max", v.upper[k]}});
  j["box"] = box;
  j["search"] = {{"plants", v.search_plants},
                 {"corners", v.corner_plants},
                 {"sobol_points", v.options.search_points},
                 {"polish_iterations", v.options.polish_iterations},
                 {"seed", v.options.seed}};
  j["certificate"] = {{"plants", v.certificate_plants},
                      {"epsilon", v.options.epsilon},
                      {"beta", v.options.beta},
                      {"conditions", conditions(v)},
                      {"budget", v.budget > 0 ? ordered_json(v.budget) : ordered_json(nullptr)},
                      {"peak_u_limit", detail::per_coordinate(v.coordinates, v.peak_limit)}};
  j["rollouts"] = v.rollouts;
  j["seconds"] = v.seconds;
  ordered_json rows = ordered_json::array();
  const int ref = static_cast<int>(v.sets.size()) - 1;
  for (size_t c = 0; c < v.cases.size(); ++c)
    for (size_t m = 0; m < v.modes.size(); ++m) {
      ordered_json sets = ordered_json::object();
      for (size_t s = 0; s < v.sets.size(); ++s) {
        const eval::VerifyCell& cell = v.at(static_cast<int>(s), c, m);
        ordered_json worst = ordered_json::object();
        for (size_t t = 0; t < cell.worst.size(); ++t) {
          const eval::WorstCase& w = cell.worst[t];
          ordered_json params = ordered_json::object();
          for (size_t k = 0; k < v.parameters.size(); ++k)
            params[v.parameters[k]] = w.plant.values[k];
          worst[w.target] = {{"value", json_number(w.value)},
                             {"diverged", w.metrics.diverged},
                             {"ise", json_number(w.metrics.ise)},
                             {"peak_u", detail::per_coordinate(v.coordinates, w.metrics.peak_u)},
                             {"plant", params},
                             {"unit", w.plant.unit},
                             {"ratio_to_reference",
                              json_number(worst_ratio(w.value, v.at(ref, c, m).worst[t].value))}};
        }
        sets[v.sets[s]] = {{"worst", worst},
                           {"certificate",
                            {{"diverged", cell.cert_diverged},
                             {"over_budget", cell.cert_over_budget},
                             {"outside_limits", cell.cert_outside_limits},
                             {"violations", cell.cert_violations},
                             {"bound", cell.cert_bound}}}};
      }
      rows.push_back({{"case", v.cases[c]}, {"mode", v.modes[m]}, {"sets", sets}});
    }
  j["rows"] = rows;
  return j.dump(1) + "\n";
}

std::string verification_markdown(const eval::Verification& v) {
  std::ostringstream o;
  const int ref = static_cast<int>(v.sets.size()) - 1;
  const bool two = ref > 0;
  o << "# Verification\n\n"
    << "Gain sets: " << detail::join(v.sets)
    << (two ? " (the reference: " + v.sets.back() + ")" : "") << ". The box: ";
  std::vector<std::string> box;
  for (size_t k = 0; k < v.parameters.size(); ++k)
    box.push_back(v.parameters[k] + " " + short_number(v.lower[k], 4) + "–" +
                  short_number(v.upper[k], 4));
  o << detail::join(box) << ".\n\n"
    << "**Worst case over the box**, per set and (case, mode): a search of " << v.search_plants
    << " plants (" << search_text(v) << "), then a compass search of up to "
    << v.options.polish_iterations << " iterations from the worst of each target; " << v.rollouts
    << " rollouts in " << short_number(v.seconds, 3)
    << " s. Peaks and ISE over the plants where the set converges; "
    << "`divergence`: the costliest plant found, one on which the set diverges above all.\n";
  for (size_t c = 0; c < v.cases.size(); ++c)
    for (size_t m = 0; m < v.modes.size(); ++m) {
      o << "\n### " << v.cases[c] << ", " << v.modes[m] << "\n\n| target |";
      for (const auto& s : v.sets) o << " " << s << " | at the plant |";
      if (two) o << " ratio |";
      o << "\n|---|";
      for (size_t s = 0; s < v.sets.size(); ++s) o << "---|---|";
      o << (two ? "---|\n" : "\n");
      const auto& targets = v.at(0, c, m).worst;
      for (size_t t = 0; t < targets.size(); ++t) {
        o << "| " << targets[t].target << " |";
        for (size_t s = 0; s < v.sets.size(); ++s) {
          const eval::WorstCase& w = v.at(static_cast<int>(s), c, m).worst[t];
          o << " " << value_text(w.value) << " | " << box_point_text(v, w.plant) << " |";
        }
        if (two)
          o << " "
            << short_number(
                   worst_ratio(v.at(0, c, m).worst[t].value, v.at(ref, c, m).worst[t].value), 3)
            << " |";
        o << "\n";
      }
    }
  o << "\n**Certificate.** " << v.certificate_plants
    << " plants drawn i.i.d. uniform in the box (ε = " << short_number(v.options.epsilon, 3)
    << ", β = " << short_number(v.options.beta, 3)
    << ": N = ⌈ln β / ln(1 − ε)⌉). A plant violates when the set diverges on it";
  const std::string limits = limits_text(v);
  if (!limits.empty()) o << ", or a peak |u_i| exceeds its absolute limit (" << limits << ")";
  if (v.budget > 0)
    o << ", or a peak |u_i| exceeds " << short_number(v.budget, 3) << " × "
      << (two ? "the reference's" : "the set's own") << " worst case over the box ("
      << (v.options.budget > 0 ? "--budget"
                               : "the problem's budget for unseen plants: peak_u_unseen, else "
                                 "peak_u_relative")
      << ")";
  if (v.joint_limits)
    o << ", or the run leaves a joint's position or velocity limits (constraints.joint_limits, "
         "velocity_limits)";
  o << ".";
  if (!(v.budget > 0))
    o << " No relative peak condition: the problem sets no constraints.peak_u_relative or "
         "peak_u_unseen and no --budget was given"
      << (limits.empty() ? ", nor an absolute limit." : ".");
  o << " With k violations among N, P(violation) ≤ ε(k) at confidence 1 − β (the one-sided "
       "Clopper–Pearson limit). The bound assumes the plants met in use are drawn independently "
       "and uniformly from this box; it is a statement about these gains, not about the tuner.\n\n"
    << "| set | case | mode | diverged | over a peak limit | past a joint's position or velocity "
       "limit | ε(k) |\n|---|---|---|---|---|---|---|\n";
  for (size_t s = 0; s < v.sets.size(); ++s)
    for (size_t c = 0; c < v.cases.size(); ++c)
      for (size_t m = 0; m < v.modes.size(); ++m) {
        const eval::VerifyCell& cell = v.at(static_cast<int>(s), c, m);
        o << "| " << v.sets[s] << " | " << v.cases[c] << " | " << v.modes[m] << " | "
          << cell.cert_diverged << " | " << cell.cert_over_budget << " | "
          << cell.cert_outside_limits << " | " << short_number(cell.cert_bound, 3) << " |\n";
      }
  return o.str();
}

std::string verification_summary(const eval::Verification& v) {
  std::ostringstream o;
  o << "verify: " << v.search_plants << " plants searched and " << v.certificate_plants
    << " i.i.d. per set and (case, mode), " << v.rollouts << " rollouts in "
    << short_number(v.seconds, 3) << " s\n";
  for (size_t s = 0; s < v.sets.size(); ++s) {
    int diverging = 0, violations = 0;
    double bound = 0;
    std::string worst;
    for (size_t c = 0; c < v.cases.size(); ++c)
      for (size_t m = 0; m < v.modes.size(); ++m) {
        const eval::VerifyCell& cell = v.at(static_cast<int>(s), c, m);
        diverging += std::isinf(cell.worst.back().value);  // the divergence target
        violations = std::max(violations, cell.cert_violations);
        if (cell.cert_bound > bound) {
          bound = cell.cert_bound;
          worst = v.cases[c] + " " + v.modes[m];
        }
      }
    o << v.sets[s] << ": "
      << (diverging == 0 ? std::string("no diverging plant found")
                         : "diverges in " + std::to_string(diverging) + " (case, mode)s")
      << "; certificate: at most " << violations << " of " << v.certificate_plants
      << " violate, P(violation) <= " << short_number(bound, 3) << " at "
      << short_number(100 * (1 - v.options.beta), 3) << " % (worst: " << worst << ")\n";
  }
  return o.str();
}

}  // namespace sltune::io

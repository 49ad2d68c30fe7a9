#include "sltune/io/tune_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "json_values.hpp"
#include "sltune/io/outputs.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

/// What a training constraint's value is, with its unit (report.md's constraint table).
std::string constraint_meaning(const std::string& name) {
  auto is = [&](const char* prefix) { return name.rfind(prefix, 0) == 0; };
  if (name == "condition21")
    return "the margin condition (21) asks for at (k1_0, k2_0) minus the margin there, over "
           "max(1, the margin asked for)";
  if (name == "bandwidth")
    return "minus the smallest margin of the learned loop's poles against constraints.bandwidth "
           "along the training runs (docs/controller.md): -1 far below max_hz, 0 with the "
           "fastest on it";
  if (name == "condition21_along_run")
    return "the largest shortfall of condition (21) along the training runs";
  if (name == "sampled_margin")
    return "minus the sampled loop's smallest margin at the gain margin (docs/controller.md): "
           "-1 far from the limit, 0 on it";
  if (is("peak_u:"))
    return "the largest peak |u| of a training run over its limit, minus 1 (-0.2: 20 % under "
           "the limit)";
  if (is("joint_limit:"))
    return "the joint's largest excursion past its URDF limits, as a fraction of its range "
           "(-0.05: it stayed 5 % of the range inside them)";
  if (is("velocity_limit:"))
    return "the joint's largest speed |q'| of a training run over its URDF <limit velocity>, "
           "minus 1 (-0.2: 20 % under the limit)";
  if (is("worst_cost:"))
    return "the worst training plant's cost over the reference's worst, minus the allowance";
  if (is("settled_rms:")) return "the settled RMS error over the reference's, minus the allowance";
  if (name == "no_divergence")
    return "each diverged training run adds 2 - t_fail / T; -0.5 when none diverges";
  return "";
}

using nlohmann::ordered_json;
using D = control::Design<double>;
using detail::json_number;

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
ordered_json result_json(const tune::TuneProblem& tp, const tune::TuneResult& r, size_t i) {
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
  auto numbers = [](const std::vector<double>& v) {
    ordered_json a = ordered_json::array();
    for (double d : v) a.push_back(json_number(d));
    return a;
  };
  x["training_peak_ratio"] = numbers(r.training_peak_ratio[i]);
  if (i < r.holdout.size()) {
    const tune::Holdout& h = r.holdout[i];
    x["holdout"] = {{"restart_objectives", numbers(h.restart_objectives)},
                    {"restart_feasible", h.restart_feasible},
                    {"restart_violations", h.restart_violations},
                    {"chosen_restart", h.chosen},
                    {"calibration_rounds", h.calibration_rounds},
                    {"peak_scale", numbers(h.peak_scale)},
                    {"peak_ratio", numbers(h.peak_ratio)},
                    {"objective", json_number(h.evaluation.objective)},
                    {"case_mode_cost", numbers(h.evaluation.case_mode_cost)},
                    {"feasible", h.evaluation.feasible(tune::kFeasibilityTolerance)}};
    ordered_json hc = ordered_json::object();
    for (size_t k = 0; k < h.evaluation.constraints.size(); ++k)
      hc[h.evaluation.constraint_names[k]] = json_number(h.evaluation.constraints[k]);
    x["holdout"]["constraints"] = hc;
  }
  if (i < r.adversarial.size() && !r.adversarial[i].empty()) {
    ordered_json rounds = ordered_json::array();
    for (const tune::AdversarialRound& a : r.adversarial[i]) {
      ordered_json added = ordered_json::array();
      for (const eval::WorstPlant& w : a.added)
        added.push_back({{"case", tp.sim.cases[w.case_index].name},
                         {"mode", sim::to_string(tp.eval.objective.modes[w.mode_index])},
                         {"target", w.target},
                         {"excess", json_number(w.excess)},
                         {"diverged", !w.plant.limited},
                         {"plant", w.point.values},
                         {"unit", w.point.unit}});
      rounds.push_back({{"added", added}, {"met", a.added.empty()}});
    }
    x["adversarial"] = rounds;
  }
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

/// The largest of the ratios of (case, mode) k over the coordinates (NaN when none is finite).
double largest(const std::vector<double>& v, size_t k, size_t n) {
  double m = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < n && (k + 1) * n <= v.size(); ++i)
    if (std::isfinite(v[k * n + i])) m = std::isnan(m) ? v[k * n + i] : std::max(m, v[k * n + i]);
  return m;
}

/// "pair 4.21 Hz (zeta 0.71)": a pole's natural frequency and damping ratio.
std::string pole_text(const control::LoopPole& p) {
  return (p.pair ? "pair " : "") + detail::short_number(p.hz, 3) + " Hz (ζ " +
         detail::short_number(p.zeta, 2) + ")";
}

/// The loop's own poles, then the rest (the hold's and the delay's) summed up.
std::string poles_text(const std::vector<control::LoopPole>& p, bool learning) {
  const size_t own = static_cast<size_t>(control::own_poles(p, learning));
  std::vector<std::string> parts;
  for (size_t i = 0; i < own; ++i) parts.push_back(pole_text(p[i]));
  std::string s = detail::join(parts, ", ");
  int rest = 0;
  for (size_t i = own; i < p.size(); ++i) rest += p[i].pair ? 2 : 1;
  if (rest > 0)
    s += "; the hold's and the delay's " + std::to_string(rest) + " from " +
         detail::short_number(p[own].hz, 3) + " Hz";
  return s;
}

/// The loop's poles of the tuned and the problem's own gains, for report.md.
std::string poles_markdown(const eval::Verdict& v, const eval::Constraints& con) {
  if (v.poles.empty()) return "";
  std::ostringstream s;
  s << "### The loop's poles on the true plant\n\n"
       "Each pole of the learned loop (d_hat's included) as its natural frequency and damping "
       "ratio, at the initial gains and at the last gains of the run (docs/controller.md); in the "
       "sampled reading as s = ln(z) / h, the hold's and the delay's poles summed up. "
    << (con.bandwidth_hz > 0
            ? "Training held every pole of the loop (in the sampled reading the sampled loop's "
              "own) below " +
                  detail::short_number(con.bandwidth_hz, 4) + " Hz (constraints.bandwidth).\n\n"
            : std::string("No bandwidth limit was set (constraints.bandwidth)."
                          "\n\n"))
    << "| case, mode | gains | at the start | at the end |\n|---|---|---|---|\n";
  for (const eval::LoopPoles& p : v.poles)
    s << "| " << p.case_name << ", " << p.mode << " | " << p.set << " | "
      << poles_text(p.start, p.learning) << " | " << (p.diverged ? "diverged; before that " : "")
      << poles_text(p.end, p.learning) << " |\n";
  s << "\n";
  return s.str();
}

ordered_json poles_json(const std::vector<control::LoopPole>& p) {
  ordered_json out = ordered_json::array();
  for (const control::LoopPole& x : p)
    out.push_back({{"hz", json_number(x.hz)}, {"zeta", json_number(x.zeta)}, {"pair", x.pair}});
  return out;
}

ordered_json summary_json(const eval::VerdictSummary& s) {
  return {{"ise_ratio_mean", json_number(s.ise_ratio_mean)},
          {"ise_ratio_max", json_number(s.ise_ratio_max)},
          {"worst_ise_ratio_max", json_number(s.worst_ratio_max)},
          {"rms_settled_ratio_max", json_number(s.rms_ratio_max)},
          {"peak_abs_u_ratio_max", json_number(s.peak_ratio_max)},
          {"diverged", s.diverged}};
}

ordered_json verdict_json(const eval::Verdict& v) {
  ordered_json out;
  out["adopt"] = v.adoption.adopt;
  out["reasons"] = v.adoption.reasons;
  ordered_json worse = ordered_json::array();
  for (const auto& w : v.adoption.worse)
    worse.push_back(
        {{"criterion", w.criterion}, {"ratio", json_number(w.ratio)}, {"where", w.where}});
  out["worse"] = worse;
  ordered_json sets = ordered_json::array();
  for (const auto& c : v.comparisons)
    sets.push_back({{"plant_set", c.plant_set},
                    {"plants", c.plants},
                    {"summary", summary_json(eval::summarise(eval::dominance(c, 0, 1, 0)))}});
  out["comparisons"] = sets;
  if (!v.loop.empty()) {
    ordered_json ideal = ordered_json::array();
    for (const auto& c : v.ideal)
      ideal.push_back({{"plant_set", c.plant_set},
                       {"plants", c.plants},
                       {"summary", summary_json(eval::summarise(eval::dominance(c, 0, 1, 0)))}});
    out["loop"] = v.loop;
    out["ideal_loop"] = ideal;
  }
  const eval::BoxCheck& b = v.box;
  out["box"] = !b.run ? ordered_json(nullptr)
                      : ordered_json{{"search_plants", b.search_plants},
                                     {"certificate_plants", b.certificate_plants},
                                     {"diverging", b.diverging},
                                     {"certificate_diverged", b.certificate_diverged},
                                     {"certificate_allowed", json_number(b.certificate_allowed)},
                                     {"divergence_bound", json_number(b.divergence_bound)},
                                     {"certificate_outside_limits",
                                      b.limits ? ordered_json(b.certificate_outside) : nullptr},
                                     {"confidence", json_number(1 - b.beta)},
                                     {"rollouts", b.rollouts},
                                     {"seconds", json_number(b.seconds)}};
  ordered_json poles = ordered_json::array();
  for (const eval::LoopPoles& p : v.poles)
    poles.push_back({{"case", p.case_name},
                     {"mode", p.mode},
                     {"set", p.set},
                     {"diverged", p.diverged},
                     {"start", poles_json(p.start)},
                     {"end", poles_json(p.end)}});
  out["poles"] = poles;
  const eval::Neighbourhood& n = v.neighbourhood;
  out["neighbourhood"] = !n.run ? ordered_json(nullptr)
                                : ordered_json{{"designs", n.designs},
                                               {"diverged", n.diverged},
                                               {"lost", n.lost},
                                               {"worst_ise_ratio", json_number(n.worst_ise_ratio)},
                                               {"worst", n.worst}};
  return out;
}

/// The box run and the neighbourhood of the verdict, for report.md.
std::string box_markdown(const eval::Verdict& v) {
  std::ostringstream s;
  const eval::BoxCheck& b = v.box;
  if (b.run) {
    s << "The uncertainty box: per case and mode " << b.search_plants
      << " plants searched for a diverging one (corners where there are few, Sobol points, a "
         "compass search), "
      << (b.diverging.empty() ? std::string("none found")
                              : "found in " + std::to_string(b.diverging.size()) + ": " +
                                    detail::join(b.diverging, "; "))
      << "; " << b.certificate_diverged << " of " << b.certificate_plants
      << " i.i.d. plants diverge in the worst case and mode, so P(divergence) <= "
      << detail::short_number(b.divergence_bound, 3) << " at confidence "
      << detail::short_number(1 - b.beta, 4);
    if (b.limits)
      s << "; " << b.certificate_outside
        << " converge outside a joint's position or velocity limits in the worst case and mode";
    s << " (" << b.rollouts << " rollouts, " << detail::short_number(b.seconds, 3)
      << " s). `sltune verify` runs the full search.\n\n";
  } else {
    s << "The uncertainty box was not run (" << v.box.not_run
      << "): this verdict holds for the validation plants alone.\n\n";
  }
  const eval::Neighbourhood& n = v.neighbourhood;
  if (n.run) {
    s << "The neighbourhood: the gains rounded to 3 significant digits and each free parameter "
         "+-1 % ("
      << n.designs << " designs) on the validation plants and the true plant: "
      << (n.diverged.empty() ? std::string("none diverges")
                             : detail::join(n.diverged, ", ") + " diverge")
      << (n.lost.empty() ? std::string(", all hold the verdict")
                         : ", " + detail::join(n.lost, ", ") + " lose the verdict")
      << "; the worst mean ISE ratio to the problem's own gains is "
      << detail::short_number(n.worst_ise_ratio, 3) << " (" << n.worst << ").\n\n";
  }
  return s.str();
}

/// The effort limits of the true plant's URDF, per joint (empty for a plant not read from one),
/// and the file.
std::pair<std::vector<double>, std::string> urdf_efforts(const sim::Problem& p) {
  return std::visit(
      [](const auto& plant) {
        std::pair<std::vector<double>, std::string> out;
        if constexpr (requires { plant.model->limits; }) {
          for (const auto& l : plant.model->limits) out.first.push_back(l.effort);
          out.second = plant.model->file;
        }
        return out;
      },
      p.truth);
}

/// How the adopted gains keep peak |u|, for the verdict's sentence: ", and keep peak |u| within
/// the budget" only with a relative budget (which the verdict judged), "within its absolute
/// limit" with absolute limits (likewise); "" without either.
std::string peak_promise(const eval::Constraints& con) {
  bool limits = false;
  for (double l : con.verdict_peak_limits()) limits = limits || l > 0;
  if (con.peak_u_relative > 0)
    return limits ? ", and keep peak |u| within the budget and every peak |u_i| within its "
                    "absolute limit"
                  : ", and keep peak |u| within the budget";
  return limits ? ", and keep every peak |u_i| within its absolute limit" : "";
}

/// What the verdict holds peak |u| to, after the tables: the relative budget, or that there is
/// none; the absolute limits per coordinate, where they come from (the URDF's efforts, a
/// fraction of them on the training plants), and whether every peak of the tuned gains on the
/// verdict's plants is within them.
std::string peak_limits_text(const tune::TuneProblem& problem, const eval::Verdict& v) {
  const eval::Constraints& con = problem.eval.constraints;
  const std::vector<std::string> coords = problem.sim.coordinates();
  const std::vector<double>& limit = con.verdict_peak_limits();
  std::vector<std::string> limited;
  for (size_t i = 0; i < limit.size() && i < coords.size(); ++i)
    if (limit[i] > 0) limited.push_back(coords[i] + " " + detail::short_number(limit[i], 4));
  std::ostringstream s;
  if (con.peak_u_relative > 0)
    s << "Budget: " << detail::short_number(con.peak_u_relative, 3)
      << " × the problem's own gains' peak (training and true plant), allowed on unseen plants: "
      << detail::short_number(con.unseen_peak(), 3) << ".";
  else
    s << "No relative peak budget (constraints.peak_u_relative is not set): the peak ratios are "
         "for information"
      << (limited.empty() ? ", and the problem sets no absolute peak limit either." : ".");
  if (limited.empty()) return s.str();
  s << " Absolute peak limits: " << detail::join(limited);
  const auto [efforts, file] = urdf_efforts(problem.sim);
  if (!efforts.empty() && efforts == limit) {
    s << ", the effort limits of " << file;
    if (!con.peak_u_limit.empty())
      for (size_t i = 0; i < limit.size(); ++i)
        if (limit[i] > 0) {
          s << " (the training plants held to " << detail::short_number(con.peak_u[i] / limit[i], 3)
            << " × them)";
          break;
        }
  } else if (!con.peak_u_limit.empty()) {
    s << " (the training plants held to constraints.peak_u)";
  }
  // The tuned gains' (set 0) largest peak per coordinate over the verdict's plants where they
  // converge.
  std::vector<double> peak(limit.size(), 0.0);
  for (const auto& c : v.comparisons)
    for (const auto& cell : c.cells.front())
      for (const auto& plant : cell.peak_per_plant)
        for (size_t i = 0; i < peak.size() && i < plant.size(); ++i)
          if (plant[i] > peak[i]) peak[i] = plant[i];  // NaN (diverged) never is
  std::vector<std::string> above, largest;
  for (size_t i = 0; i < limit.size() && i < coords.size(); ++i) {
    if (!(limit[i] > 0)) continue;
    const std::string t = coords[i] + " " + detail::short_number(peak[i], 4) + " of " +
                          detail::short_number(limit[i], 4);
    (peak[i] > limit[i] ? above : largest).push_back(t);
  }
  if (above.empty())
    s << ". Every peak |u_i| of the tuned gains on these plants is within its limit (the largest: "
      << detail::join(largest) << ").";
  else
    s << ". Above its limit on these plants: " << detail::join(above) << ".";
  return s.str();
}

/// report.json's at_bounds: [{name, bound, value[, case]}].
ordered_json at_bounds_json(const tune::DesignSpace& space, const tune::TuneResult& r) {
  ordered_json a = ordered_json::array();
  for (const tune::AtBound& b : tune::at_bounds(space, r)) {
    ordered_json x = {{"name", std::string(b.name())},
                      {"bound", b.upper ? "upper" : "lower"},
                      {"value", b.value}};
    if (!b.case_name.empty()) x["case"] = b.case_name;
    a.push_back(x);
  }
  return a;
}

}  // namespace

namespace {

/// The largest value of `b`'s parameter, the design's others held, at which the loop at the
/// initial gains stays under max_hz in each of the problem's readings (the bandwidth is
/// increasing in each gain and rate); its value itself when the training runs' bandwidth
/// constraint is within 1e-3 of active, or for a parameter the initial loop does not depend on
/// (alpha1, alpha2) infinity otherwise.
double bandwidth_allows(const tune::TuneProblem& problem, const tune::TuneResult& result,
                        const tune::AtBound& b, double max_hz) {
  const eval::Evaluation& e = result.evaluations[b.design];
  for (size_t k = 0; k < e.constraints.size(); ++k)
    if (e.constraint_names[k] == "bandwidth" && e.constraints[k] > -1e-3) return b.value;
  const std::string_view name = b.name();
  if (name == "alpha1" || name == "alpha2") return INFINITY;
  auto fastest = [&](double x) {
    control::Design<double> d = result.designs[b.design];
    d[b.index] = x;
    double hz = 0;
    for (sim::Mode m : problem.eval.objective.modes) {
      if (m == sim::Mode::kContinuous) {
        hz = std::max(hz, control::continuous_poles(d, d.k1_0, d.k2_0).back().hz);
        continue;
      }
      const auto p = control::sampled_poles(d, d.k1_0, d.k2_0, problem.sim.settings.step,
                                            problem.sim.settings.loop.delay);
      hz = std::max(hz, p[control::own_poles(p, d.alpha_d != 0) - 1].hz);
    }
    return hz;
  };
  if (!(fastest(b.value) < max_hz)) return b.value;
  double lo = b.value, hi = b.value;
  while (fastest(hi) < max_hz)
    if ((hi *= 2) > 1e12 * b.value) return INFINITY;
  for (int i = 0; i < 60; ++i) {
    const double mid = std::sqrt(lo * hi);
    (fastest(mid) < max_hz ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

std::string at_bounds_line(const tune::TuneProblem& problem, const tune::TuneResult& result) {
  const tune::DesignSpace& space = problem.space;
  const double max_hz = problem.eval.constraints.bandwidth_hz;
  std::vector<std::string> parts;
  for (const tune::AtBound& b : tune::at_bounds(space, result)) {
    const std::string name(b.name());
    std::string t = (b.case_name.empty() ? "" : b.case_name + ": ") + name + " = " +
                    detail::short_number(b.value, 6) + " (" + (b.upper ? "upper" : "lower");
    const double most =
        b.upper && max_hz > 0 ? bandwidth_allows(problem, result, b, max_hz) : INFINITY;
    // A learning rate's minimum of 0 switches its learning off: there is nothing below it.
    if (!b.upper && space.p[b.index].lo == 0)
      t += ", 0: no learning)";
    else if (!(most > b.value * (1 + 1e-3)))
      t += "; the loop is at its bandwidth of " + detail::short_number(max_hz, 4) +
           " Hz (constraints.bandwidth): a wider bound would not be used)";
    else if (std::isfinite(most))
      t += "; widen design." + name + ".max to at most " + detail::short_number(most, 3) +
           ": beyond, the loop at the initial gains is faster than " +
           detail::short_number(max_hz, 4) + " Hz)";
    else
      t += "; widen design." + name + (b.upper ? ".max" : ".min") + " if the robot allows)";
    parts.push_back(t);
  }
  return parts.empty() ? "" : "at a bound of design: " + detail::join(parts);
}

/// The real loop's effects in words ("the ideal loop" without any).
std::string loop_text(const sim::RealLoop& l) {
  std::vector<std::string> parts;
  auto largest = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m = std::max(m, x);
    return detail::short_number(m, 3);
  };
  if (l.delay > 0) parts.push_back(std::to_string(l.delay) + "-sample delay");
  if (l.any(l.position_resolution))
    parts.push_back("encoders of " + largest(l.position_resolution));
  if (l.any(l.position_noise)) parts.push_back("position noise " + largest(l.position_noise));
  if (l.differenced)
    parts.push_back("velocity differenced" +
                    (l.velocity_cutoff > 0
                         ? " through " + detail::short_number(l.velocity_cutoff, 3) + " Hz"
                         : std::string()));
  if (l.any(l.velocity_noise)) parts.push_back("velocity noise " + largest(l.velocity_noise));
  if (l.lag > 0) parts.push_back(detail::short_number(1e3 * l.lag, 3) + " ms torque lag");
  if (l.any(l.rate_limit)) parts.push_back("rate limit " + largest(l.rate_limit) + " N m/s");
  if (l.any(l.saturation)) parts.push_back("drives clipping");
  if (l.elastic) parts.push_back("elastic joints");
  return parts.empty() ? "the ideal loop" : detail::join(parts);
}

namespace {
/// "validation set: mean ISE ratio <= 0.8, ..." of each comparison, joined by "; ".
std::string comparisons_text(const std::vector<eval::Comparison>& cmps) {
  std::vector<std::string> parts;
  for (const auto& c : cmps) {
    const auto sum = eval::summarise(eval::dominance(c, 0, 1, 0));
    parts.push_back(c.plant_set +
                    ": mean ISE ratio <= " + detail::short_number(sum.ise_ratio_max, 3) +
                    ", worst plant <= " + detail::short_number(sum.worst_ratio_max, 3) +
                    ", peak |u| <= " + detail::short_number(sum.peak_ratio_max, 3) + "x, " +
                    std::to_string(sum.diverged) + " diverged");
  }
  return detail::join(parts, "; ");
}
}  // namespace

std::string verdict_line(const eval::Verdict& v) {
  std::ostringstream s;
  s << (v.adoption.adopt ? "verdict: adopt" : "verdict: do not adopt as is") << " (against the "
    << "problem's own gains" << (v.loop.empty() ? "" : ", on the real loop: " + v.loop) << "; "
    << comparisons_text(v.comparisons) << "); " << eval::worse_line(v.adoption.worse);
  const eval::BoxCheck& b = v.box;
  if (b.run)
    s << "; box: " << b.search_plants << " plants searched and " << b.certificate_plants
      << " i.i.d. per (case, mode), "
      << (b.diverging.empty() ? std::string("none diverges")
                              : std::to_string(b.diverging.size()) + " (case, mode)s diverge")
      << ", P(divergence) <= " << detail::short_number(b.divergence_bound, 2) << " at "
      << detail::short_number(100 * (1 - b.beta), 3) << " %"
      << (b.limits
              ? ", " + std::to_string(b.certificate_outside) + " of them outside the joints' limits"
              : std::string());
  else
    s << "; box: not run (" << v.box.not_run << ": validation plants only)";
  const eval::Neighbourhood& n = v.neighbourhood;
  if (n.run) {
    s << "; neighbours (rounded, +-1 %): " << n.designs;
    for (const std::string& d : n.diverged) s << ", " << d << " diverges";
    for (const std::string& d : n.lost) s << ", " << d << " loses the verdict";
    if (n.diverged.empty() && n.lost.empty()) s << ", all hold the verdict";
    s << ", worst mean ISE ratio " << detail::short_number(n.worst_ise_ratio, 3) << " (" << n.worst
      << ")";
  }
  if (!v.ideal.empty()) s << "; on the ideal loop: " << comparisons_text(v.ideal);
  return s.str();
}

std::string front_json(const tune::TuneProblem& problem, tune::FrontOf of,
                       const std::vector<tune::FrontPoint>& front,
                       const std::vector<eval::Verdict>& verdicts) {
  ordered_json j;
  j["problem"] = problem.sim.name;
  j["front_of"] = std::string(tune::to_string(of));
  j["reference"] = {{"label", "problem gains"},
                    {"ise_ratio", 1.0},
                    {"peak_abs_u_ratio", 1.0},
                    {"rms_settled_ratio", 1.0}};
  ordered_json points = ordered_json::array();
  for (size_t k = 0; k < front.size(); ++k) {
    ordered_json p;
    p["budget"] = front[k].budget;
    p["gains"] = detail::design_json(front[k].result.designs.front());
    p["feasible"] = front[k].result.feasible();
    p["evaluations"] = front[k].result.evals;
    p["seconds"] = front[k].result.seconds;
    p["verdict"] = verdict_json(verdicts[k]);
    points.push_back(p);
  }
  j["front"] = points;
  return j.dump(2) + "\n";
}

std::string tune_report_json(const tune::TuneProblem& problem, const tune::TuneOptions& o,
                             const tune::TuneResult& r, const eval::Verdict& v) {
  ordered_json j;
  j["problem"] = problem.sim.name;
  j["description"] = problem.description;
  j["problem_file"] = problem.sim.source;
  j["verdict"] = verdict_json(v);
  ordered_json options;
  tune::option_fields(o, [&](const char* name, const auto& v, bool changes_result) {
    if (changes_result) options[name] = v;
  });
  j["optimizer"] = options;
  const auto& u = problem.eval.uncertainty;
  j["training"] = sampling_text(u.training);
  j["validation"] = sampling_text(u.validation);
  j["aggregate"] = problem.eval.objective.aggregation.text();
  j["normalise"] = problem.eval.objective.normalise_by_reference ? "problem_gains" : "reference";
  std::vector<std::string> modes;
  for (sim::Mode m : problem.eval.objective.modes) modes.emplace_back(sim::to_string(m));
  j["modes"] = modes;
  ordered_json steps = ordered_json::object();
  for (size_t c = 0; c < problem.sim.cases.size() && 2 * c + 1 < r.substeps.size(); ++c)
    if (r.substeps[2 * c] > 0)
      steps[problem.sim.cases[c].name] = {{"continuous", r.substeps[2 * c]},
                                          {"sampled", r.substeps[2 * c + 1]}};
  j["substeps"] = {
      {"setting", problem.sim.settings.substeps == 0 ? ordered_json("auto")
                                                     : ordered_json(problem.sim.settings.substeps)},
      {"training", steps}};
  j["evaluations"] = r.evals;
  j["seconds"] = r.seconds;
  j["rollouts"] = r.rollouts;
  j["interrupted"] = r.interrupted;
  j["feasible"] = r.feasible();
  j["constraint_tolerance"] = tune::kFeasibilityTolerance;
  j["terminations"] = r.terminations;
  j["at_bounds"] = at_bounds_json(problem.space, r);
  ordered_json results = ordered_json::array();
  for (size_t i = 0; i < r.designs.size(); ++i) results.push_back(result_json(problem, r, i));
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
                                 const tune::TuneResult& r, const eval::Verdict& v) {
  std::ostringstream s;
  const auto& u = problem.eval.uncertainty;
  s << "# Tuning report: " << problem.sim.name << "\n\n";
  if (!problem.description.empty()) s << problem.description << "\n\n";
  s << "## Verdict: " << (v.adoption.adopt ? "adopt the tuned gains" : "do not adopt as is")
    << "\n\n";
  if (v.adoption.adopt)
    s << "In every case and mode, on the validation plants and on the true plant, the tuned gains "
         "never diverge, track with a lower mean ISE than the problem's own gains, no worse on "
         "the worst plant, with a settled RMS error no larger (or within the problem's "
         "settled-RMS allowance)"
      << peak_promise(problem.eval.constraints) << ".\n\n";
  else
    for (const auto& why : v.adoption.reasons) s << "- " << why << "\n";
  if (!v.adoption.adopt) s << "\n";
  s << "Against the problem's own gains, " << eval::worse_line(v.adoption.worse) << ".\n\n";
  if (!v.loop.empty())
    s << "Judged on the real loop: " << v.loop << " (docs/real-arm.md). On the ideal loop, "
      << "without any of these, the same sets compare so: " << comparisons_text(v.ideal) << ".\n\n";
  s << box_markdown(v) << poles_markdown(v, problem.eval.constraints);
  const bool one = r.designs.size() == 1;
  const size_t n = problem.sim.coordinates().size();
  for (const auto& c : v.comparisons) {
    const bool set = c.plants > 1;
    s << "### " << c.plant_set << " (" << c.plants << (set ? " plants" : " plant") << ")\n\n"
      << "| case, mode | diverged (tuned / own) | mean ISE ratio | worst-plant ISE ratio | "
         "settled RMS ratio | peak \\|u\\| ratio |"
      << (set && one ? " training peak ratio | held-out peak ratio |" : "")
      << "\n|---|---|---|---|---|---|" << (set && one ? "---|---|" : "") << "\n";
    const auto d = eval::dominance(c, 0, 1);
    for (size_t k = 0; k < d.size(); ++k) {
      double peak = std::numeric_limits<double>::quiet_NaN();
      for (double p : d[k].peak_ratio)
        if (std::isfinite(p)) peak = std::isnan(peak) ? p : std::max(peak, p);
      const int common = c.common[k];
      auto with_ci = [&](double x, const eval::Interval& ci) {
        std::string t = detail::short_number(x, 3);
        if (common > 1 && std::isfinite(ci.lo))
          t += " [" + detail::short_number(ci.lo, 3) + ", " + detail::short_number(ci.hi, 3) + "]";
        return t;
      };
      s << "| " << c.cases[d[k].case_index] << ", " << c.modes[d[k].mode_index] << " | "
        << d[k].diverged << " / " << d[k].diverged_reference << " | "
        << with_ci(d[k].ise_ratio, d[k].ise_ci) << " | " << with_ci(d[k].worst_ratio, d[k].worst_ci)
        << " | " << with_ci(d[k].rms_ratio, d[k].rms_ci) << " | " << detail::short_number(peak, 4)
        << " |";
      if (set && one)
        s << " " << detail::short_number(largest(r.training_peak_ratio[0], k, n), 4) << " | "
          << (r.holdout.empty() ? "–"
                                : detail::short_number(largest(r.holdout[0].peak_ratio, k, n), 4))
          << " |";
      s << "\n";
    }
    s << "\n";
  }
  s << "Ratios are the tuned gains' over the problem's own, on the plants where both converge; "
       "in brackets 95 % intervals (paired bootstrap over the plants). Peak ratios are the "
       "largest over the coordinates of the largest peak |u| over the plants. "
    << peak_limits_text(problem, v) << "\n\n";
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
  s << "- result: " << r.brief() << "\n";
  if (const std::string b = at_bounds_line(problem, r); !b.empty()) s << "- " << b << "\n";
  s << "\n";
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
    s << "| constraint (<= 0 when met) | value | what the value is |\n|---|---|---|\n";
    for (size_t k = 0; k < e.constraints.size(); ++k)
      s << "| " << e.constraint_names[k] << " | " << detail::short_number(e.constraints[k]) << " | "
        << constraint_meaning(e.constraint_names[k]) << " |\n";
    s << "\n";
  }
  s << "Stages ended: ";
  for (size_t k = 0; k < r.terminations.size(); ++k) s << (k ? "; " : "") << r.terminations[k];
  s << "\n";
  return s.str();
}

}  // namespace sltune::io

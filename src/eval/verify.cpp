// The worst-case search over the uncertainty box and the scenario certificate (verify.hpp).
//
// The search, per set and (case, mode): a global stage (the box's corners, where the extremes
// of a mechanical model's response usually lie, then Sobol points), every plant run once for
// every target at once; then for each target a compass search from its best point (steps of a
// quarter of the box along each dimension, halved when no step improves, projected on the box),
// each iteration's candidates of every target of the (case, mode) in one batched evaluation.
// Everything is seeded and follows plant indices alone: the same answer at any thread count.
#include "sltune/eval/verify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "sltune/error.hpp"

namespace sltune::eval {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kFirstStep = 0.25;  // of the box, per dimension
constexpr double kLastStep = 1.0 / 1024;

/// Target t of a set on one (case, mode) at a plant: what the search maximises. Targets 0..n-1:
/// peak |u_i| where the set converges (-inf where it diverges), n: ISE likewise, n + 1: the ISE
/// with a diverging plant worst of all (+inf).
double target_value(const PlantMetrics& m, int t, int n) {
  if (t == n + 1) return m.diverged ? kInf : m.ise;
  if (m.diverged) return -kInf;
  return t < n ? m.peak_u[t] : m.ise;
}

std::vector<std::string> target_names(const std::vector<std::string>& coordinates) {
  std::vector<std::string> names;
  for (const auto& c : coordinates) names.push_back("peak_u:" + c);
  names.push_back("ise");
  names.push_back("divergence");
  return names;
}

/// Every plant's metrics for one set on one (case, mode) of comparison `c`.
std::vector<PlantMetrics> metrics_of(const Comparison& c, int set, int cm) {
  const CompareCell& cell = c.cells[set][cm];
  std::vector<PlantMetrics> out(c.plants);
  for (int p = 0; p < c.plants; ++p) {
    out[p].diverged = std::isnan(cell.ise_per_plant[p]);
    out[p].ise = cell.ise_per_plant[p];
    out[p].peak_u = cell.peak_per_plant[p];
    out[p].outside_limits = cell.outside_limits[p];
  }
  return out;
}

BoxPoint point_of(const Uncertainty& u, const PlantSample& s, const std::vector<double>& unit) {
  BoxPoint b{unit, {}};
  std::visit(
      [&](const auto& plant) {
        for (const ParamRange& r : u.params) b.values.push_back(plant.p[r.index]);
      },
      s.plant);
  if (u.disturbance_hi > u.disturbance_lo) b.values.push_back(s.disturbance_scale);
  return b;
}

std::vector<double> unit_row(const std::vector<double>& pts, int i, int dims) {
  return {pts.begin() + static_cast<long>(i) * dims, pts.begin() + static_cast<long>(i + 1) * dims};
}

/// The compass search of one set on one (case, mode) for every target at once, from the global
/// stage's best plant of each; `run` evaluates a list of unit points.
template <class Run>
void polish(std::vector<WorstCase>& worst, int dims, int n, int iterations, Run&& run,
            long long& plants_run) {
  const int nt = static_cast<int>(worst.size());
  std::vector<double> step(nt, kFirstStep);
  for (int it = 0; it < iterations; ++it) {
    std::vector<std::vector<double>> candidates;
    std::vector<int> owner;
    for (int t = 0; t < nt; ++t) {
      // Done: the step is below resolution, or a diverging plant has been found.
      if (step[t] < kLastStep || worst[t].value == kInf) continue;
      for (int j = 0; j < dims; ++j)
        for (double sign : {-1.0, 1.0}) {
          std::vector<double> x = worst[t].plant.unit;
          x[j] = std::clamp(x[j] + sign * step[t], 0.0, 1.0);
          if (x[j] == worst[t].plant.unit[j]) continue;
          candidates.push_back(std::move(x));
          owner.push_back(t);
        }
    }
    if (candidates.empty()) break;
    const auto [points, metrics] = run(candidates);
    plants_run += static_cast<long long>(candidates.size());
    std::vector<char> improved(nt, 0);
    for (size_t k = 0; k < candidates.size(); ++k) {
      const int t = owner[k];
      const double v = target_value(metrics[k], t, n);
      if (v > worst[t].value) {
        worst[t] = {worst[t].target, points[k], metrics[k], v};
        improved[t] = 1;
      }
    }
    for (int t = 0; t < nt; ++t)
      if (!improved[t]) step[t] /= 2;
  }
}

/// A copy of `problem` with its case `c` alone, of `spec` with mode `m` alone.
struct OneGroup {
  OneGroup(const sim::Problem& problem, const EvalSpec& spec, int c, int m) : p(problem), s(spec) {
    p.cases = {problem.cases[c]};
    s.objective.modes = {spec.objective.modes[m]};
  }
  sim::Problem p;
  EvalSpec s;
};

}  // namespace

int certificate_size(double epsilon, double beta) {
  if (!(epsilon > 0 && epsilon < 1) || !(beta > 0 && beta < 1))
    throw ArgumentError("certificate: expected 0 < epsilon < 1 and 0 < beta < 1");
  return static_cast<int>(std::ceil(std::log(beta) / std::log1p(-epsilon)));
}

double clopper_pearson_upper(int k, int n, double beta) {
  if (n <= 0 || k < 0 || k > n || !(beta > 0 && beta < 1))
    throw ArgumentError("clopper_pearson_upper: expected 0 <= k <= n, n > 0, 0 < beta < 1");
  if (k == n) return 1;
  if (k == 0) return 1 - std::pow(beta, 1.0 / n);
  // P(X <= k) for X ~ B(n, p) falls from 1 to 0 as p goes from 0 to 1: bisect for beta.
  auto cdf = [&](double p) {
    double sum = 0;
    for (int i = 0; i <= k; ++i)
      sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) +
                      i * std::log(p) + (n - i) * std::log1p(-p));
    return sum;
  };
  double lo = 0, hi = 1;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) > beta ? lo : hi) = mid;
  }
  return hi;
}

namespace {

/// The plants of the box at unit points `units`, labelled PREFIX:i.
std::vector<PlantSample> box_plants(const sim::Problem& problem, const Uncertainty& u,
                                    const std::vector<std::vector<double>>& units,
                                    const std::string& prefix) {
  std::vector<PlantSample> out;
  for (size_t i = 0; i < units.size(); ++i)
    out.push_back(box_plant(problem, u, units[i], prefix + ":" + std::to_string(i)));
  return out;
}

/// What a verification is of: the sets, cases, modes, the box's parameters and bounds, the
/// certificate's budget and limits, and a cell per set and (case, mode), still empty.
Verification frame(const sim::Problem& problem, const EvalSpec& spec,
                   const std::vector<LabelledGains>& sets, const VerifyOptions& options) {
  const Uncertainty& u = spec.uncertainty;
  Verification v;
  static_cast<ResultAxes&>(v) = result_axes(problem, spec, sets);
  v.options = options;
  std::visit(
      [&](const auto& plant) {
        for (const ParamRange& r : u.params) {
          v.parameters.emplace_back(plant.params()[r.index].name);
          v.lower.push_back(r.lo);
          v.upper.push_back(r.hi);
          v.nominal.push_back(plant.p[r.index]);
        }
      },
      problem.nominal);
  if (u.disturbance_hi > u.disturbance_lo) {
    v.parameters.emplace_back("disturbance");
    v.lower.push_back(u.disturbance_lo);
    v.upper.push_back(u.disturbance_hi);
    v.nominal.push_back(1);
  }
  const Constraints& con = spec.constraints;
  // The certificate's plants are unseen by the tuner: the budget is what the verdict allows
  // unseen plants (peak_u_unseen, else peak_u_relative). Without a relative budget the
  // problem's peak limits are absolute ones (peak_u: its joints' efforts), and 1 x the
  // reference's peak is no limit of the problem's.
  v.budget = options.budget > 0 ? options.budget : con.unseen_peak();
  v.peak_limit = con.verdict_peak_limits();
  v.peak_limit.resize(problem.dof(), 0.0);
  v.joint_limits = !con.joint_lower.empty() || !con.velocity_limit.empty();
  v.cells.assign(sets.size(),
                 std::vector<VerifyCell>(problem.cases.size() * spec.objective.modes.size()));
  return v;
}

/// The worst-case search into v's cells: corners (where there are few enough) and Sobol points,
/// every set on every (case, mode) at once, then a compass search from each target's worst.
void search(Verification& v, const sim::Problem& problem, const EvalSpec& spec,
            const std::vector<LabelledGains>& sets, const VerifyOptions& options) {
  const Uncertainty& u = spec.uncertainty;
  const int dims = u.dims(), ns = static_cast<int>(sets.size()), n = problem.dof();
  const int nc = static_cast<int>(problem.cases.size()),
            nm = static_cast<int>(spec.objective.modes.size());
  std::vector<std::vector<double>> global;
  if (dims <= kMaxCornerDims) {
    const std::vector<double> c = unit_points(Sampling::kCorners, 0, dims, 0);
    for (int i = 0; i < (1 << dims); ++i) global.push_back(unit_row(c, i, dims));
  }
  const std::vector<double> sobol =
      unit_points(Sampling::kSobol, options.search_points, dims, stream_seed(options.seed, 1));
  for (int i = 0; i < options.search_points; ++i) global.push_back(unit_row(sobol, i, dims));
  const int steps = 1 + ns * nc * nm + (options.certificate ? 1 : 0);
  auto step = [&](const std::string& what, int done) {
    if (options.progress) options.progress(what, done, steps);
  };
  step("box search, " + std::to_string(global.size()) + " plants", 0);
  const std::vector<PlantSample> global_plants = box_plants(problem, u, global, "search");
  const Comparison g = compare(problem, spec, sets, global_plants, "search", options.threads);
  v.rollouts += static_cast<long long>(global.size()) * ns * nc * nm;

  const std::vector<std::string> names = target_names(v.coordinates);
  for (int s = 0; s < ns; ++s)
    for (int c = 0; c < nc; ++c)
      for (int m = 0; m < nm; ++m) {
        const int cm = c * nm + m;
        const std::vector<PlantMetrics> at = metrics_of(g, s, cm);
        std::vector<WorstCase>& worst = v.cells[s][cm].worst;
        for (size_t t = 0; t < names.size(); ++t) {
          int best = 0;
          for (int p = 1; p < g.plants; ++p)
            if (target_value(at[p], static_cast<int>(t), n) >
                target_value(at[best], static_cast<int>(t), n))
              best = p;
          worst.push_back({names[t], point_of(u, global_plants[best], global[best]), at[best],
                           target_value(at[best], static_cast<int>(t), n)});
        }
        step("compass search" + std::string(ns > 1 ? ", " + sets[s].label : "") + ", " +
                 problem.cases[c].name + " " + std::string(sim::to_string(spec.objective.modes[m])),
             1 + (s * nc + c) * nm + m);
        const OneGroup one(problem, spec, c, m);
        const std::vector<LabelledGains> set{{sets[s].label, {sets[s].per_case[c]}}};
        long long ran = 0;
        polish(
            worst, dims, n, options.polish_iterations,
            [&](const std::vector<std::vector<double>>& units) {
              const std::vector<PlantSample> plants = box_plants(problem, u, units, "polish");
              const Comparison r = compare(one.p, one.s, set, plants, "polish", options.threads);
              std::vector<BoxPoint> points;
              for (size_t i = 0; i < units.size(); ++i)
                points.push_back(point_of(u, plants[i], units[i]));
              return std::pair{points, metrics_of(r, 0, 0)};
            },
            ran);
        v.rollouts += ran;
      }
  v.search_plants = static_cast<int>(global.size());
  v.corner_plants = v.search_plants - options.search_points;
}

/// The certificate into v's cells: N plants i.i.d. uniform in the box (a stream of their own),
/// the violations of each set (a divergence, a peak over the budget x the reference's worst peak
/// found when there is a budget or over an absolute limit, or a joint's position or velocity
/// past its limits) and their Clopper-Pearson bound.
void certify(Verification& v, const sim::Problem& problem, const EvalSpec& spec,
             const std::vector<LabelledGains>& sets, const VerifyOptions& options) {
  const int dims = spec.uncertainty.dims(), ns = static_cast<int>(sets.size()), n = problem.dof();
  const int ncm = static_cast<int>(v.cells[0].size());
  v.certificate_plants = certificate_size(options.epsilon, options.beta);
  if (options.progress)
    options.progress("certificate, " + std::to_string(v.certificate_plants) + " plants",
                     1 + ns * ncm, 2 + ns * ncm);
  const std::vector<double> iid =
      unit_points(Sampling::kUniform, v.certificate_plants, dims, stream_seed(options.seed, 2));
  std::vector<std::vector<double>> cert_units;
  for (int i = 0; i < v.certificate_plants; ++i) cert_units.push_back(unit_row(iid, i, dims));
  const Comparison cert =
      compare(problem, spec, sets, box_plants(problem, spec.uncertainty, cert_units, "certificate"),
              "certificate", options.threads);
  v.rollouts += static_cast<long long>(v.certificate_plants) * ns * ncm;
  for (int s = 0; s < ns; ++s)
    for (int cm = 0; cm < ncm; ++cm) {
      VerifyCell& cell = v.cells[s][cm];
      const std::vector<WorstCase>& ref = v.cells[ns - 1][cm].worst;
      for (const PlantMetrics& pm : metrics_of(cert, s, cm)) {
        bool over = false;
        for (int i = 0; i < n && !pm.diverged; ++i) {
          const double ref_worst = ref[i].value;  // the reference's worst peak |u_i| found
          over =
              over ||
              (v.budget > 0 && std::isfinite(ref_worst) && pm.peak_u[i] > v.budget * ref_worst) ||
              (v.peak_limit[i] > 0 && pm.peak_u[i] > v.peak_limit[i]);
        }
        cell.cert_diverged += pm.diverged;
        cell.cert_over_budget += over;
        cell.cert_outside_limits += pm.outside_limits;
        cell.cert_violations += pm.diverged || over || pm.outside_limits;
      }
      cell.cert_bound =
          clopper_pearson_upper(cell.cert_violations, v.certificate_plants, options.beta);
    }
}

}  // namespace

Verification verify(const sim::Problem& problem, const EvalSpec& spec,
                    const std::vector<LabelledGains>& sets, const VerifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (sets.empty()) throw ArgumentError("verify: no gain set");
  if (spec.uncertainty.dims() == 0)
    throw ConfigError(problem.source,
                      "verify: the problem has no uncertainty box (uncertainty.parameters)");
  if (options.search_points < 0 || options.polish_iterations < 0)
    throw ArgumentError("verify: expected search_points >= 0 and polish_iterations >= 0");
  Verification v = frame(problem, spec, sets, options);
  search(v, problem, spec, sets, options);
  if (options.certificate) certify(v, problem, spec, sets, options);
  v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return v;
}

std::vector<WorstPlant> worst_plants(const sim::Problem& problem, const EvalSpec& spec,
                                     const LabelledGains& set,
                                     const std::vector<PlantSample>& plants, int count,
                                     const VerifyOptions& options, double tolerance) {
  VerifyOptions o = options;
  o.certificate = false;
  const Verification v = verify(problem, spec, {set}, o);
  std::vector<PlantSample> limited;
  for (const PlantSample& p : plants)
    if (p.limited) limited.push_back(p);
  const Comparison known = compare(problem, spec, {set}, limited, "training", options.threads);
  const int n = problem.dof(), nm = static_cast<int>(v.modes.size());
  std::vector<WorstPlant> found;
  for (int cm = 0; cm < static_cast<int>(v.cells[0].size()); ++cm) {
    const std::vector<PlantMetrics> at = metrics_of(known, 0, cm);
    const std::vector<WorstCase>& worst = v.cells[0][cm].worst;
    for (int t = 0; t < static_cast<int>(worst.size()); ++t) {
      double best = -kInf;
      for (const PlantMetrics& m : at) best = std::max(best, target_value(m, t, n));
      const double w = worst[t].value;
      // Divergence stands for itself only where the set diverges (else it is the ISE's).
      if (t == n + 1 && w != kInf) continue;
      const double excess = w == kInf ? (best == kInf ? 1.0 : kInf) : w / best;
      if (!(excess > 1 + tolerance)) continue;
      PlantSample s =
          box_plant(problem, spec.uncertainty, worst[t].plant.unit,
                    "worst:" + v.cases[cm / nm] + ":" + v.modes[cm % nm] + ":" + worst[t].target);
      s.scored = s.limited = !worst[t].metrics.diverged;  // a diverging one: stability
      found.push_back({s, worst[t].plant, worst[t].target, cm / nm, cm % nm, excess});
    }
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const WorstPlant& a, const WorstPlant& b) { return a.excess > b.excess; });
  std::vector<WorstPlant> out;
  for (WorstPlant& f : found) {
    if (static_cast<int>(out.size()) == count) break;
    const bool seen = std::any_of(
        out.begin(), out.end(), [&](const WorstPlant& o) { return o.point.unit == f.point.unit; });
    if (!seen) out.push_back(std::move(f));
  }
  return out;
}

}  // namespace sltune::eval

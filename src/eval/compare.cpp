#include "sltune/eval/compare.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "plan.hpp"
#include "sltune/eval/cluster.hpp"
#include "transport.hpp"

namespace sltune::eval {
namespace {

struct RunMetrics {
  bool diverged = false;
  double ise = 0, rms_norm = 0;
  std::vector<double> rms, max_abs, peak_u, q_min, q_max, peak_qd;
  double pulse_peak = 0, recovery = 0;
  double margin_min = 0;
};

RunMetrics measure(const sim::RolloutResult<double>& r, const Objective& obj) {
  RunMetrics m;
  m.diverged = r.diverged;
  for (int i = 0; i < r.whole.ise.size(); ++i) {
    m.ise += obj.error_weight[i] * r.whole.ise(i);
    m.rms.push_back(r.settled.samples ? std::sqrt(r.settled.sum_sq(i) / r.settled.samples) : 0.0);
    m.rms_norm += m.rms.back() * m.rms.back();
    m.max_abs.push_back(r.settled.max_abs(i));
    m.peak_u.push_back(r.peak_u(i));
    m.q_min.push_back(r.q_min(i));
    m.q_max.push_back(r.q_max(i));
    m.peak_qd.push_back(r.peak_qd(i));
  }
  m.rms_norm = std::sqrt(m.rms_norm);
  m.margin_min = r.margin_min;
  m.pulse_peak = r.pulse_peak;
  m.recovery = r.recovery;
  return m;
}

template <detail::FieldsOf<RunMetrics> S, class F>
void fields(S& m, F&& f) {
  f(m.diverged), f(m.ise), f(m.rms_norm), f(m.pulse_peak), f(m.recovery), f(m.margin_min);
  f(m.rms), f(m.max_abs), f(m.peak_u), f(m.q_min), f(m.q_max), f(m.peak_qd);
}

/// Every set on every (case, mode, plant) through the evaluator's plan, runs indexed
/// ((set x cases + case) x modes + mode) x plants + plant; over MPI each rank runs its share of
/// the blocks and the runs go round after.
std::vector<RunMetrics> run_sets(const sim::Problem& problem, const EvalSpec& spec,
                                 const std::vector<LabelledGains>& sets,
                                 const std::vector<PlantSample>& plants, int threads) {
  const int nc = static_cast<int>(problem.cases.size()), np = static_cast<int>(plants.size());
  const int nm = static_cast<int>(spec.objective.modes.size());
  const int groups = static_cast<int>(sets.size()) * nc * nm;
  std::vector<RunMetrics> runs(static_cast<size_t>(groups) * np);
  const detail::RolloutInputs in(problem, plants);
  const detail::Plan plan(groups, np);
  const detail::Share mine = plan.share(cluster::rank());
  std::vector<detail::Place> places;
  for (int g = 0; g < groups; ++g) places.push_back({(g / nm) % nc, spec.objective.modes[g % nm]});
  auto run = [&](const auto& b) {
    const auto& design = sets[b.jobs[0] / (np * nc * nm)].per_case[b.c];
    sim::RolloutResult<double> out[sim::kMaxBatchWidth];
    sim::rollout_batch(b.truths, b.scenarios, b.count, *b.nominal, *b.grid, b.settings, design,
                       true, out);
    for (int l = 0; l < b.count; ++l) runs[b.jobs[l]] = measure(out[l], spec.objective);
  };
  detail::run_items(in, plan, mine, threads > 0 ? threads : omp_get_max_threads(), places, run);
  if (!cluster::distributed()) return runs;
  cluster::Buffer buffer;
  for (int j = mine.first_job; j < mine.last_job; ++j) detail::pack(buffer, runs[j]);
  std::vector<cluster::Buffer> all = cluster::allgather(buffer);
  for (int r = 0; r < cluster::size(); ++r) {
    const detail::Share theirs = plan.share(r);
    for (int j = theirs.first_job; j < theirs.last_job; ++j)
      runs[j] = detail::unpack<RunMetrics>(all[r]);
  }
  return runs;
}

/// A number in three significant digits, for the verdict's reasons.
std::string ratio(double r) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", r);
  return b;
}

/// Keeps in `worse` the largest ratio above `above` of each criterion, with where it is (the
/// first where equal).
void note_worse(std::vector<Worse>& worse, const std::string& criterion, double r,
                const std::string& where, double above = 1) {
  if (!(r > above)) return;  // NaN too
  for (Worse& w : worse)
    if (w.criterion == criterion) {
      if (r > w.ratio) w = {criterion, r, where};
      return;
    }
  worse.push_back({criterion, r, where});
}

/// The cell of one set on one (case, mode) from its runs (one per plant) and the plants where
/// every set converges.
CompareCell tabulate(const RunMetrics* runs, int plants, const std::vector<int>& common, int n,
                     bool has_pulse, const Constraints& con) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CompareCell cell;
  cell.rms_settled.assign(n, 0.0);
  cell.max_settled.assign(n, 0.0);
  cell.peak_u.assign(n, 0.0);
  cell.has_pulse = has_pulse;
  cell.margin_min = INFINITY;
  for (int p = 0; p < plants; ++p) {
    const RunMetrics& r = runs[p];
    cell.diverged += r.diverged;
    cell.margin_min = std::min(cell.margin_min, r.margin_min);
    cell.ise_per_plant.push_back(r.diverged ? nan : r.ise);
    cell.rms_per_plant.push_back(r.diverged ? nan : r.rms_norm);
    cell.peak_per_plant.push_back(r.diverged ? std::vector<double>(n, nan) : r.peak_u);
  }
  // Per limited coordinate, the largest of `excess(run, i)` over the converged runs (NaN for
  // none), and each run's outside_limits where it is > 0.
  cell.outside_limits.assign(plants, 0);
  auto worst_over = [&](std::vector<double>& out, auto excess) {
    for (int i = 0; i < n; ++i) {
      double worst = -INFINITY;
      for (int p = 0; p < plants; ++p)
        if (!runs[p].diverged) {
          const double x = excess(runs[p], i);
          worst = std::max(worst, x);
          cell.outside_limits[p] = cell.outside_limits[p] || x > 0;
        }
      out.push_back(std::isfinite(worst) ? worst : nan);
    }
  };
  if (!con.joint_lower.empty())
    worst_over(cell.joint_excursion, [&](const RunMetrics& r, int i) {
      return con.joint_excursion(i, r.q_min[i], r.q_max[i]);
    });
  if (!con.velocity_limit.empty())
    worst_over(cell.speed_excess,
               [&](const RunMetrics& r, int i) { return con.speed_excess(i, r.peak_qd[i]); });
  for (int p : common) {
    const RunMetrics& r = runs[p];
    cell.ise_mean += r.ise;
    cell.ise_worst = std::max(cell.ise_worst, r.ise);
    for (int i = 0; i < n; ++i) {
      cell.rms_settled[i] += r.rms[i];
      cell.max_settled[i] = std::max(cell.max_settled[i], r.max_abs[i]);
      cell.peak_u[i] = std::max(cell.peak_u[i], r.peak_u[i]);
    }
    cell.pulse_peak_mean += r.pulse_peak;
    cell.pulse_peak_worst = std::max(cell.pulse_peak_worst, r.pulse_peak);
    cell.recovery_mean += r.recovery;
    cell.recovery_worst = std::max(cell.recovery_worst, r.recovery);
  }
  const double k = common.empty() ? nan : static_cast<double>(common.size());
  if (common.empty()) {
    cell.ise_worst = cell.pulse_peak_worst = cell.recovery_worst = nan;
    cell.max_settled.assign(n, nan);
    cell.peak_u.assign(n, nan);
  }
  cell.ise_mean /= k;
  for (double& v : cell.rms_settled) v /= k;
  cell.pulse_peak_mean /= k;
  cell.recovery_mean /= k;
  return cell;
}

}  // namespace

ResultAxes result_axes(const sim::Problem& problem, const EvalSpec& spec,
                       const std::vector<LabelledGains>& sets) {
  ResultAxes a;
  for (const auto& s : sets) {
    a.sets.push_back(s.label);
    a.gains.push_back(s.per_case);
  }
  for (const auto& c : problem.cases) a.cases.push_back(c.name);
  for (sim::Mode m : spec.objective.modes) a.modes.emplace_back(sim::to_string(m));
  a.coordinates = problem.coordinates();
  return a;
}

Comparison compare(const sim::Problem& problem, const EvalSpec& spec,
                   const std::vector<LabelledGains>& sets, const std::vector<PlantSample>& plants,
                   const std::string& plant_set, int threads) {
  Comparison cmp;
  static_cast<ResultAxes&>(cmp) = result_axes(problem, spec, sets);
  cmp.plant_set = plant_set;
  cmp.plants = static_cast<int>(plants.size());
  const int ns = static_cast<int>(sets.size()), nc = static_cast<int>(problem.cases.size());
  const int nm = static_cast<int>(spec.objective.modes.size()), np = cmp.plants;
  const std::vector<RunMetrics> runs = run_sets(problem, spec, sets, plants, threads);
  auto runs_of = [&](int s, int c, int m) { return runs.data() + ((s * nc + c) * nm + m) * np; };
  cmp.cells.assign(ns, std::vector<CompareCell>(nc * nm));
  for (int c = 0; c < nc; ++c)
    for (int m = 0; m < nm; ++m) {
      std::vector<int> common;
      for (int p = 0; p < np; ++p) {
        bool all = true;
        for (int s = 0; s < ns; ++s) all = all && !runs_of(s, c, m)[p].diverged;
        if (all) common.push_back(p);
      }
      cmp.common.push_back(static_cast<int>(common.size()));
      const bool has_pulse = !problem.cases[c].disturbance.pulses.empty();
      for (int s = 0; s < ns; ++s)
        cmp.cells[s][c * nm + m] =
            tabulate(runs_of(s, c, m), np, common, problem.dof(), has_pulse, spec.constraints);
    }
  return cmp;
}

bool Dominance::dominates() const {
  return diverged == 0 && ise_ratio < 1 &&
         std::all_of(peak_ratio.begin(), peak_ratio.end(), [](double r) { return r <= 1; });
}

bool dominates_everywhere(const std::vector<Dominance>& d) {
  return std::all_of(d.begin(), d.end(), [](const Dominance& x) { return x.dominates(); });
}

std::vector<Dominance> dominance(const Comparison& c, int a, int b, int resamples,
                                 std::uint64_t seed) {
  std::vector<Dominance> out;
  const int n = static_cast<int>(c.coordinates.size()), ns = static_cast<int>(c.sets.size());
  for (int ci = 0; ci < static_cast<int>(c.cases.size()); ++ci)
    for (int m = 0; m < static_cast<int>(c.modes.size()); ++m) {
      const CompareCell &x = c.at(a, ci, m), &y = c.at(b, ci, m);
      // The plants where every set converges, as the cells' statistics.
      std::vector<int> common;
      for (int p = 0; p < c.plants; ++p) {
        bool all = true;
        for (int s = 0; s < ns; ++s) all = all && !std::isnan(c.at(s, ci, m).ise_per_plant[p]);
        if (all) common.push_back(p);
      }
      // The ratios on plants `idx` (with repeats): mean ISE, worst ISE, mean RMS, peak per
      // coordinate.
      auto ratios = [&](const std::vector<int>& idx) {
        std::vector<double> sum(3 + n, 0.0), ref(3 + n, 0.0);
        for (int p : idx) {
          sum[0] += x.ise_per_plant[p], ref[0] += y.ise_per_plant[p];
          sum[1] = std::max(sum[1], x.ise_per_plant[p]),
          ref[1] = std::max(ref[1], y.ise_per_plant[p]);
          sum[2] += x.rms_per_plant[p], ref[2] += y.rms_per_plant[p];
          for (int i = 0; i < n; ++i) {
            sum[3 + i] = std::max(sum[3 + i], x.peak_per_plant[p][i]);
            ref[3 + i] = std::max(ref[3 + i], y.peak_per_plant[p][i]);
          }
        }
        for (size_t k = 0; k < sum.size(); ++k) sum[k] /= ref[k];
        return sum;
      };
      Dominance d{
          ci, m,  x.diverged, y.diverged, x.ise_mean / y.ise_mean, x.ise_worst / y.ise_worst, 0, {},
          {}, {}, {},         {}};
      for (int i = 0; i < n; ++i) d.peak_ratio.push_back(x.peak_u[i] / y.peak_u[i]);
      d.peak_ci.resize(n);
      if (!common.empty()) {
        d.rms_ratio = ratios(common)[2];
        // Paired bootstrap: resample the common plants with replacement, the same plants for
        // both sets; the 2.5 and 97.5 percentiles of each ratio.
        std::mt19937_64 rng(stream_seed(seed, static_cast<std::uint64_t>(ci * c.modes.size() + m)));
        std::vector<std::vector<double>> draws(3 + n);
        std::vector<int> idx(common.size());
        for (int r = 0; r < resamples; ++r) {
          for (int& p : idx)
            p = common[static_cast<size_t>((rng() >> 11) * 0x1.0p-53 * common.size())];
          const std::vector<double> v = ratios(idx);
          for (size_t k = 0; k < v.size(); ++k) draws[k].push_back(v[k]);
        }
        auto interval = [&](std::vector<double>& v) {
          if (v.empty()) return Interval{};
          std::sort(v.begin(), v.end());
          const auto at = [&](double q) {
            return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
          };
          return Interval{at(0.025), at(0.975)};
        };
        d.ise_ci = interval(draws[0]);
        d.worst_ci = interval(draws[1]);
        d.rms_ci = interval(draws[2]);
        for (int i = 0; i < n; ++i) d.peak_ci[i] = interval(draws[3 + i]);
      } else {
        d.rms_ratio = std::numeric_limits<double>::quiet_NaN();
      }
      out.push_back(d);
    }
  return out;
}

std::vector<LoopPoles> loop_poles(const sim::Problem& problem, const std::vector<sim::Mode>& modes,
                                  const std::vector<LabelledGains>& sets) {
  std::vector<LoopPoles> out;
  const double h = problem.settings.step;
  for (size_t c = 0; c < problem.cases.size(); ++c)
    for (sim::Mode m : modes)
      for (const LabelledGains& g : sets) {
        const control::Design<double>& d = g.per_case[c];
        const sim::RolloutResult<double> r = sim::simulate(problem, problem.cases[c], d, m);
        auto at = [&](double k1, double k2) {
          return m == sim::Mode::kSampled
                     ? control::sampled_poles(d, k1, k2, h, problem.settings.loop.delay)
                     : control::continuous_poles(d, k1, k2);
        };
        out.push_back({problem.cases[c].name, std::string(sim::to_string(m)), g.label,
                       at(d.k1_0, d.k2_0), at(r.final_k1, r.final_k2), d.alpha_d != 0, r.diverged});
      }
  return out;
}

LabelledGains problem_gains(const sim::Problem& problem) {
  LabelledGains l{"problem gains", {}};
  for (const auto& c : problem.cases) l.per_case.push_back(c.design);
  return l;
}

std::vector<Comparison> compare_standard(const sim::Problem& problem, const EvalSpec& spec,
                                         const std::vector<LabelledGains>& sets, int threads) {
  std::vector<Comparison> out;
  const auto validation = validation_plants(problem, spec.uncertainty);
  if (!validation.empty())
    out.push_back(compare(problem, spec, sets, validation, "validation set", threads));
  out.push_back(compare(problem, spec, sets, {{problem.truth, 1.0, "true"}},
                        "the problem's true plant", threads));
  return out;
}

VerdictSummary summarise(const std::vector<Dominance>& verdict) {
  VerdictSummary s;
  int n = 0;
  auto up = [](double& to, double v) {
    if (std::isfinite(v)) to = std::max(to, v);
  };
  for (const Dominance& d : verdict) {
    s.diverged += d.diverged;
    up(s.ise_ratio_max, d.ise_ratio);
    up(s.worst_ratio_max, d.worst_ratio);
    up(s.rms_ratio_max, d.rms_ratio);
    for (double p : d.peak_ratio) up(s.peak_ratio_max, p);
    if (std::isfinite(d.ise_ratio)) s.ise_ratio_mean += d.ise_ratio, ++n;
  }
  s.ise_ratio_mean = n > 0 ? s.ise_ratio_mean / n : std::numeric_limits<double>::quiet_NaN();
  return s;
}

Adoption adoption(const std::vector<Comparison>& cmps, int a, double budget, double unseen,
                  const std::vector<double>& peak_limit, double settled) {
  Adoption out;
  out.settled = settled;
  auto fail = [&](const std::string& why) {
    out.adopt = false;
    out.reasons.push_back(why);
  };
  for (const Comparison& c : cmps) {
    const double allowance = c.plants == 1 ? budget : unseen;
    for (const Dominance& d : dominance(c, a, static_cast<int>(c.sets.size()) - 1, 0)) {
      const std::string where =
          c.cases[d.case_index] + ", " + c.modes[d.mode_index] + " (" + c.plant_set + ")";
      const std::string at =
          c.cases[d.case_index] + " " + c.modes[d.mode_index] + ", " + c.plant_set;
      note_worse(out.worse, "divergence", d.diverged - d.diverged_reference, at, 0);
      note_worse(out.worse, "mean ISE", d.ise_ratio, at);
      note_worse(out.worse, "worst-plant ISE", d.worst_ratio, at);
      note_worse(out.worse, "settled RMS", d.rms_ratio, at);
      for (size_t i = 0; i < d.peak_ratio.size(); ++i)
        note_worse(out.worse, "peak |u_" + c.coordinates[i] + "|", d.peak_ratio[i], at);
      if (d.diverged > 0) fail(where + ": diverges on " + std::to_string(d.diverged) + " plant(s)");
      if (d.ise_ratio >= 1) fail(where + ": mean ISE " + ratio(d.ise_ratio) + " x the reference's");
      if (d.worst_ratio > 1) fail(where + ": worst plant's ISE " + ratio(d.worst_ratio) + " x");
      if (settled > 0 && d.rms_ratio > settled)
        fail(where + ": settled RMS error " + ratio(d.rms_ratio) + " x the reference's" +
             (settled == 1 ? "" : ", above " + ratio(settled)));
      for (size_t i = 0; i < d.peak_ratio.size() && allowance > 0; ++i)
        if (d.peak_ratio[i] > allowance)
          fail(where + ": peak |u_" + c.coordinates[i] + "| " + ratio(d.peak_ratio[i]) +
               " x, above " + ratio(allowance));
      const CompareCell& cell = c.at(a, d.case_index, d.mode_index);
      for (size_t i = 0; i < peak_limit.size(); ++i) {
        double peak = 0;
        for (const auto& plant : cell.peak_per_plant)
          if (plant[i] > peak) peak = plant[i];  // NaN (diverged) never is
        if (peak_limit[i] > 0 && peak > peak_limit[i])
          fail(where + ": peak |u_" + c.coordinates[i] + "| " + ratio(peak) + ", above its limit " +
               ratio(peak_limit[i]));
      }
    }
  }
  std::stable_sort(out.worse.begin(), out.worse.end(), [](const Worse& x, const Worse& y) {
    const bool dx = x.criterion == "divergence", dy = y.criterion == "divergence";
    return dx != dy ? dx : x.ratio > y.ratio;
  });
  return out;
}

Adoption adoption(const std::vector<Comparison>& cmps, int a, const Constraints& con) {
  Adoption out = adoption(cmps, a, con.peak_u_relative, con.unseen_peak(),
                          con.verdict_peak_limits(), con.settled_allowance());
  for (const Comparison& c : cmps)
    for (size_t ci = 0; ci < c.cases.size(); ++ci)
      for (size_t m = 0; m < c.modes.size(); ++m) {
        const CompareCell& cell = c.at(a, static_cast<int>(ci), static_cast<int>(m));
        const std::string where = c.cases[ci] + ", " + c.modes[m] + " (" + c.plant_set + "): ";
        for (size_t i = 0; i < cell.joint_excursion.size(); ++i)
          if (cell.joint_excursion[i] > 0) {
            out.adopt = false;
            out.reasons.push_back(where + "leaves the limits of " + c.coordinates[i] + " by " +
                                  ratio(cell.joint_excursion[i]));
          }
        for (size_t i = 0; i < cell.speed_excess.size(); ++i)
          if (cell.speed_excess[i] > 0) {
            out.adopt = false;
            out.reasons.push_back(where + "peak |q'_" + c.coordinates[i] + "| " +
                                  ratio(1 + cell.speed_excess[i]) + "x its velocity limit");
          }
      }
  return out;
}

namespace {

/// A ratio above 1 in three significant digits, or more where three would round it to "1".
std::string worse_ratio(double r) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", r);
  if (std::string(b) == "1") std::snprintf(b, sizeof b, "%.6g", r);
  return b;
}

}  // namespace

std::string worse_line(const std::vector<Worse>& worse) {
  std::string s = "worse on:";
  for (size_t i = 0; i < worse.size(); ++i)
    s += (i ? ", " : " ") +
         (worse[i].criterion == "divergence"
              ? "divergence on " + ratio(worse[i].ratio) + " more plant(s)"
              : worse[i].criterion + " " + worse_ratio(worse[i].ratio) + "x") +
         " (" + worse[i].where + ")";
  return worse.empty() ? s + " nothing" : s;
}

std::string adoption_markdown(const Adoption& ad, const std::string& a, const std::string& b) {
  std::string settled;
  if (ad.settled == 1)
    settled = "settled RMS error no larger, ";
  else if (ad.settled > 0)
    settled = "settled RMS error within " + ratio(ad.settled) +
              " x (the problem's settled-RMS allowance" +
              (ad.settled > 1 ? ": it accepts more settled error than the reference's" : "") +
              "), ";
  std::string s =
      "Adopt " + a + " over " + b +
      " (the tune's verdict: no divergence, lower mean ISE, a worst plant no costlier, " + settled +
      "the problem's peak budgets and joint limits): " + (ad.adopt ? "yes" : "no") + "\n";
  for (const std::string& r : ad.reasons) s += "- " + r + "\n";
  return s + "\n" + a + " against " + b + ", " + worse_line(ad.worse) + "\n";
}

}  // namespace sltune::eval

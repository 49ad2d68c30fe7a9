#include "sltune/eval/compare.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sltune::eval {
namespace {

struct RunMetrics {
  bool diverged = false;
  double ise = 0;
  std::vector<double> rms, max_abs, peak_u;
  double pulse_peak = 0, recovery = 0;
  double margin_min = 0;
};

RunMetrics measure(const sim::RolloutResult<double>& r, const Objective& obj) {
  RunMetrics m;
  m.diverged = r.diverged;
  for (int i = 0; i < r.whole.ise.size(); ++i) {
    m.ise += obj.error_weight[i] * r.whole.ise(i);
    m.rms.push_back(r.settled.samples ? std::sqrt(r.settled.sum_sq(i) / r.settled.samples) : 0.0);
    m.max_abs.push_back(r.settled.max_abs(i));
    m.peak_u.push_back(r.peak_u(i));
  }
  m.margin_min = r.margin_min;
  m.pulse_peak = r.pulse_peak;
  m.recovery = r.recovery;
  return m;
}

}  // namespace

Comparison compare(const sim::Problem& problem, const EvalSpec& spec,
                   const std::vector<LabelledGains>& sets, const std::vector<PlantSample>& plants,
                   const std::string& plant_set, int threads) {
  Comparison cmp;
  cmp.plant_set = plant_set;
  cmp.plants = static_cast<int>(plants.size());
  cmp.coordinates = problem.coordinates();
  for (const auto& s : sets) {
    cmp.sets.push_back(s.label);
    cmp.gains.push_back(s.per_case);
  }
  for (const auto& c : problem.cases) cmp.cases.push_back(c.name);
  for (sim::Mode m : spec.objective.modes) cmp.modes.emplace_back(sim::to_string(m));
  const int ns = static_cast<int>(sets.size()), nc = static_cast<int>(problem.cases.size());
  const int nm = static_cast<int>(spec.objective.modes.size()), np = cmp.plants;
  const int jobs = ns * nc * nm * np;
  std::vector<RunMetrics> runs(jobs);
  std::vector<sim::Scenario> scaled;  // per (case, plant) with the plant's disturbance scale
  for (int c = 0; c < nc; ++c)
    for (const PlantSample& p : plants) {
      sim::Scenario s = problem.cases[c];
      s.disturbance.scale(p.disturbance_scale);
      scaled.push_back(std::move(s));
    }
  // Batches of plants by index within each (set, case, mode), as the Evaluator forms them.
  const int width = sim::batch_width(), per = (np + width - 1) / width;
  const int nt = threads > 0 ? threads : omp_get_max_threads();
  std::vector<sim::CaseGrid> grids;
  for (const auto& c : problem.cases) grids.push_back(sim::make_grid(c, problem.settings));
#pragma omp parallel for schedule(dynamic) num_threads(nt)
  for (int b = 0; b < ns * nc * nm * per; ++b) {
    const int scm = b / per, s = scm / (nc * nm), c = (scm / nm) % nc, m = scm % nm;
    const int first = (b % per) * width, lanes = std::min(width, np - first);
    sim::SimSettings set = problem.settings;
    set.mode = spec.objective.modes[m];
    std::visit(
        [&](const auto& nominal) {
          using P = std::decay_t<decltype(nominal)>;
          const P* truths[sim::kMaxBatchWidth];
          const sim::Scenario* scenarios[sim::kMaxBatchWidth];
          sim::RolloutResult<double> out[sim::kMaxBatchWidth];
          for (int l = 0; l < lanes; ++l) {
            truths[l] = &std::get<P>(plants[first + l].plant);
            scenarios[l] = &scaled[c * np + first + l];
          }
          sim::rollout_batch(truths, scenarios, lanes, nominal, grids[c], set, sets[s].per_case[c],
                             true, out);
          for (int l = 0; l < lanes; ++l)
            runs[scm * np + first + l] = measure(out[l], spec.objective);
        },
        problem.nominal);
  }
  auto run_at = [&](int s, int c, int m, int p) -> const RunMetrics& {
    return runs[((s * nc + c) * nm + m) * np + p];
  };
  const int n = problem.dof();
  cmp.cells.assign(ns, std::vector<CompareCell>(nc * nm));
  for (int c = 0; c < nc; ++c)
    for (int m = 0; m < nm; ++m) {
      std::vector<int> common;
      for (int p = 0; p < np; ++p) {
        bool all = true;
        for (int s = 0; s < ns; ++s) all = all && !run_at(s, c, m, p).diverged;
        if (all) common.push_back(p);
      }
      cmp.common.push_back(static_cast<int>(common.size()));
      for (int s = 0; s < ns; ++s) {
        CompareCell& cell = cmp.cells[s][c * nm + m];
        cell.rms_settled.assign(n, 0.0);
        cell.max_settled.assign(n, 0.0);
        cell.peak_u.assign(n, 0.0);
        cell.has_pulse = !problem.cases[c].disturbance.pulses.empty();
        cell.margin_min = INFINITY;
        for (int p = 0; p < np; ++p) {
          const RunMetrics& r = run_at(s, c, m, p);
          cell.diverged += r.diverged;
          cell.margin_min = std::min(cell.margin_min, r.margin_min);
          cell.ise_per_plant.push_back(r.diverged ? std::numeric_limits<double>::quiet_NaN() : r.ise);
        }
        for (int p : common) {
          const RunMetrics& r = run_at(s, c, m, p);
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
        const double nan = std::numeric_limits<double>::quiet_NaN();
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
      }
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

std::vector<Dominance> dominance(const Comparison& c, int a, int b) {
  std::vector<Dominance> out;
  for (int ci = 0; ci < static_cast<int>(c.cases.size()); ++ci)
    for (int m = 0; m < static_cast<int>(c.modes.size()); ++m) {
      const CompareCell &x = c.at(a, ci, m), &y = c.at(b, ci, m);
      Dominance d{ci, m, x.diverged, y.diverged, x.ise_mean / y.ise_mean, {}};
      for (size_t i = 0; i < x.peak_u.size(); ++i) d.peak_ratio.push_back(x.peak_u[i] / y.peak_u[i]);
      out.push_back(d);
    }
  return out;
}

}  // namespace sltune::eval

#include "sltune/eval/evaluator.hpp"

#include <ceres/jet.h>
#include <omp.h>

#include <algorithm>

#include "sltune/error.hpp"

namespace sltune::eval {
namespace {

using Jet = sim::Jet7;
constexpr int kD = control::Design<double>::kSize;

/// A job's result as Jets (zero derivative part when no gradient was asked for).
struct Slot {
  Jet cost;
  VecX<Jet> peak_u;
  Jet margin_min;
  bool diverged = false;
  double t_fail = 0;
  VecX<double> ise;
};

template <typename T>
Slot to_slot(const sim::RolloutResult<T>& r, const Objective& obj, double scale, double horizon) {
  Slot s;
  s.cost = Jet(rollout_cost(r, obj, scale, horizon));
  s.peak_u.resize(r.peak_u.size());
  s.ise.resize(r.whole.ise.size());
  for (int i = 0; i < r.peak_u.size(); ++i) {
    s.peak_u(i) = Jet(r.peak_u(i));
    s.ise(i) = value_of(r.whole.ise(i));
  }
  s.margin_min = Jet(r.margin_min);
  s.diverged = r.diverged;
  s.t_fail = r.diverged ? r.t_fail : 0;
  return s;
}

std::vector<double> derivative(const Jet& j) { return std::vector<double>(j.v.data(), j.v.data() + kD); }

}  // namespace

bool Evaluation::feasible(double tol) const {
  return std::all_of(constraints.begin(), constraints.end(), [&](double g) { return g <= tol; });
}

Evaluator::Evaluator(const sim::Problem& problem, const EvalSpec& spec,
                     std::vector<PlantSample> plants, std::vector<int> cases, int threads)
    : problem_(problem), spec_(spec), plants_(std::move(plants)), cases_(std::move(cases)),
      threads_(threads > 0 ? threads : omp_get_max_threads()) {
  if (cases_.empty())
    for (size_t c = 0; c < problem.cases.size(); ++c) cases_.push_back(static_cast<int>(c));
  SLTUNE_DEMAND(!plants_.empty() && !spec_.objective.modes.empty());
  // Case weights of this evaluator's cases; all zero (e.g. tuning one case of weight 0) means
  // equal weights.
  double wsum = 0;
  for (int c : cases_) wsum += spec_.objective.case_weight.empty() ? 1.0 : spec_.objective.case_weight[c];
  if (!(wsum > 0)) spec_.objective.case_weight.clear();
  scored_ = static_cast<int>(std::count_if(plants_.begin(), plants_.end(),
                                           [](const PlantSample& p) { return p.scored; }));
  SLTUNE_DEMAND(scored_ > 0);
  for (const auto& c : problem.cases)
    for (size_t m = 0; m < spec_.objective.modes.size(); ++m)
      scale_.push_back(case_scale(problem, c, spec_.objective.error_weight));
  const bool scaled = std::any_of(plants_.begin(), plants_.end(),
                                  [](const PlantSample& p) { return p.disturbance_scale != 1.0; });
  if (scaled) {
    scaled_.resize(problem.cases.size());
    for (size_t c = 0; c < problem.cases.size(); ++c)
      for (const PlantSample& p : plants_) {
        sim::Scenario s = problem.cases[c];
        s.disturbance.scale(p.disturbance_scale);
        scaled_[c].push_back(std::move(s));
      }
  }
  const auto& lim = spec_.constraints.peak_u;
  for (int j = 0; j < jobs(); ++j)
    for (int i = 0; i < problem.dof(); ++i) peak_limit_.push_back(lim.empty() ? 0.0 : lim[i]);
}

int Evaluator::jobs() const {
  return static_cast<int>(cases_.size() * spec_.objective.modes.size() * plants_.size());
}

const sim::Scenario& Evaluator::scenario(int c, int plant) const {
  return scaled_.empty() ? problem_.cases[c] : scaled_[c][plant];
}

void Evaluator::set_reference(const std::vector<control::Design<double>>& reference) {
  const double f = spec_.constraints.peak_u_relative;
  if (!(f > 0) && !spec_.objective.normalise_by_reference) return;
  const Evaluation e = run(reference, false);
  reference_converged_.assign(jobs(), 1);
  const int nm = static_cast<int>(spec_.objective.modes.size()), np = static_cast<int>(plants_.size());
  const int n = problem_.dof();
  for (size_t k = 0; k < cases_.size(); ++k) {
    for (int m = 0; m < nm; ++m) {
      double cost = 0;
      int converged = 0;
      double& scale = scale_[cases_[k] * nm + m];
      const int first = static_cast<int>(k * nm + m) * np;
      std::vector<double> largest(n, 0.0);
      for (int p = 0; p < np; ++p) {
        const JobOutcome& j = e.jobs[first + p];
        reference_converged_[first + p] = !j.diverged;
        if (j.diverged || !plants_[p].scored) continue;
        for (int i = 0; i < n; ++i) largest[i] = std::max(largest[i], j.peak_u(i));
        cost += j.cost * scale;
        ++converged;
      }
      for (int p = 0; p < np && f > 0; ++p) {
        const JobOutcome& j = e.jobs[first + p];
        if (!plants_[p].scored) continue;
        for (int i = 0; i < n; ++i) {
          const bool own = spec_.constraints.peak_u_per_plant && !j.diverged;
          const double ref = f * (own ? j.peak_u(i) : largest[i]);
          double& lim = peak_limit_[(first + p) * n + i];
          if (ref > 0) lim = lim > 0 ? std::min(lim, ref) : ref;
        }
      }
      if (spec_.objective.normalise_by_reference && converged > 0 && cost > 0)
        scale = cost / converged;
    }
  }
}

int Evaluator::residuals_per_job() const {
  const int n = problem_.dof();
  return (problem_.settings.steps + 1) * 2 * n + n;
}

int Evaluator::num_residuals() const { return jobs() * residuals_per_job(); }

template <typename T>
void Evaluator::job_residuals(int j, const control::Design<T>& d, T* r) const {
  const auto& modes = spec_.objective.modes;
  const int nm = static_cast<int>(modes.size()), np = static_cast<int>(plants_.size());
  const int k = j / (nm * np), c = cases_[k], m = (j / np) % nm, p = j % np;
  const int n = problem_.dof(), K = problem_.settings.steps, per = residuals_per_job();
  sim::SimSettings set = problem_.settings;
  set.mode = modes[m];
  const sim::RolloutResult<T> res = std::visit(
      [&](const auto& truth) {
        const auto& nominal = std::get<std::decay_t<decltype(truth)>>(problem_.nominal);
        return sim::rollout(truth, nominal, scenario(c, p), set, d, nullptr, r);
      },
      plants_[p].plant);
  const Objective& obj = spec_.objective;
  double wsum = 0;
  for (int cc : cases_) wsum += obj.case_weight.empty() ? 1.0 : obj.case_weight[cc];
  const double w = (obj.case_weight.empty() ? 1.0 : obj.case_weight[c]) / (wsum * nm * scored_);
  if (res.diverged || !plants_[p].scored) {
    std::fill(r, r + per, T(0.0));
    if (!res.diverged) return;
    r[0] = T(std::sqrt(2.0 * w * value_of(rollout_cost(res, obj, scale_[c * nm + m], set.horizon()))));
    return;
  }
  const double h = set.step;
  for (int s = 0; s <= K; ++s) {
    const double tau = (s == 0 || s == K) ? 0.5 : 1.0;
    for (int i = 0; i < n; ++i) {
      T* row = r + 2 * n * s;
      row[i] *= std::sqrt(2.0 * w * tau * h * obj.error_weight[i] / scale_[c * nm + m]);
      row[n + i] *= std::sqrt(2.0 * w * tau * h * obj.effort_weight[i] / scale_[c * nm + m]);
    }
  }
  for (int i = 0; i < n; ++i) {
    const double lim = peak_limit(j, i);
    T* hinge = r + 2 * n * (K + 1) + i;
    *hinge = T(0.0);
    if (lim > 0 && value_of(res.peak_u(i)) > lim)
      *hinge = std::sqrt(2.0 * w * obj.divergence_penalty) * (res.peak_u(i) / lim - 1.0);
  }
}

void Evaluator::residuals(const control::Design<double>& design, double* r,
                          double* jacobian) const {
  const int n = jobs(), per = residuals_per_job();
  control::Design<Jet> dj = design.cast<Jet>();
  for (int k = 0; k < kD; ++k) dj[k].v[k] = 1.0;
#pragma omp parallel for schedule(dynamic) num_threads(threads_)
  for (int j = 0; j < n; ++j) {
    if (jacobian == nullptr) {
      job_residuals(j, design, r + static_cast<size_t>(j) * per);
      continue;
    }
    std::vector<Jet> rj(per);
    job_residuals(j, dj, rj.data());
    for (int i = 0; i < per; ++i) {
      const size_t row = static_cast<size_t>(j) * per + i;
      r[row] = rj[i].a;
      for (int k = 0; k < kD; ++k) jacobian[row * kD + k] = rj[i].v[k];
    }
  }
}

Evaluation Evaluator::evaluate(const control::Design<double>& design, bool gradient) const {
  return run(std::vector<control::Design<double>>(problem_.cases.size(), design), gradient);
}

Evaluation Evaluator::evaluate_per_case(const std::vector<control::Design<double>>& designs) const {
  SLTUNE_DEMAND(designs.size() == problem_.cases.size());
  return run(designs, false);
}

Evaluation Evaluator::run(const std::vector<control::Design<double>>& designs, bool gradient) const {
  const auto& modes = spec_.objective.modes;
  const int nm = static_cast<int>(modes.size()), np = static_cast<int>(plants_.size());
  const int n = jobs();
  const double horizon = problem_.settings.horizon();
  std::vector<Slot> slots(n);
  std::vector<control::Design<Jet>> jet_designs;
  for (const auto& d : designs) {
    control::Design<Jet> dj = d.cast<Jet>();
    for (int k = 0; k < kD; ++k) dj[k].v[k] = 1.0;
    jet_designs.push_back(dj);
  }

#pragma omp parallel for schedule(dynamic) num_threads(threads_)
  for (int j = 0; j < n; ++j) {
    const int c = cases_[j / (nm * np)], m = (j / np) % nm, p = j % np;
    sim::SimSettings set = problem_.settings;
    set.mode = modes[m];
    const sim::Scenario& sc = scenario(c, p);
    slots[j] = std::visit(
        [&](const auto& truth) {
          const auto& nominal = std::get<std::decay_t<decltype(truth)>>(problem_.nominal);
          if (gradient && plants_[p].scored)  // stability-only plants need no derivatives
            return to_slot(sim::rollout(truth, nominal, sc, set, jet_designs[c]),
                           spec_.objective, scale_[c * nm + m], horizon);
          return to_slot(sim::rollout(truth, nominal, sc, set, designs[c]), spec_.objective,
                         scale_[c * nm + m], horizon);
        },
        plants_[p].plant);
  }

  // Fixed-order reduction.
  Evaluation e;
  const Objective& obj = spec_.objective;
  // Job j enters the cost: a scored plant, and for dominance one where the reference converged.
  auto counts = [&](int j) {
    return plants_[j % np].scored &&
           (!obj.dominance || reference_converged_.empty() || reference_converged_[j]);
  };
  Jet total(0.0);
  double weight = 0;
  std::vector<Jet> per_plant;
  for (size_t k = 0; k < cases_.size(); ++k) {
    const int c = cases_[k];
    const double w = obj.case_weight.empty() ? 1.0 : obj.case_weight[c];
    for (int m = 0; m < nm; ++m) {
      const int first = static_cast<int>(k * nm + m) * np;
      per_plant.clear();
      for (int p = 0; p < np; ++p)
        if (counts(first + p)) per_plant.push_back(slots[first + p].cost);
      if (per_plant.empty())  // dominance, and the reference diverges on every plant: score all
        for (int p = 0; p < np; ++p)
          if (plants_[p].scored) per_plant.push_back(slots[first + p].cost);
      const Jet a = aggregate(obj.aggregation, per_plant);
      e.case_mode_cost.push_back(a.a);
      if (obj.worst_case) {
        total = k == 0 && m == 0 ? Jet(w * a) : std::max(total, Jet(w * a));
      } else {
        total += w * a;
        weight += w;
      }
    }
  }
  if (!obj.worst_case) total /= weight;

  for (int j = 0; j < n; ++j) {
    const Slot& s = slots[j];
    JobOutcome o;
    o.case_index = cases_[j / (nm * np)];
    o.mode_index = (j / np) % nm;
    o.plant = j % np;
    o.cost = s.cost.a;
    o.diverged = s.diverged;
    o.t_fail = s.t_fail;
    o.ise = s.ise;
    o.peak_u.resize(s.peak_u.size());
    for (int i = 0; i < s.peak_u.size(); ++i) o.peak_u(i) = s.peak_u(i).a;
    o.margin_min = s.margin_min.a;
    e.diverged += s.diverged;
    e.jobs.push_back(o);
  }

  // Constraints, each g <= 0 when met, scaled to be O(1).
  const Constraints& con = spec_.constraints;
  auto add = [&](std::string name, const Jet& g) {
    e.constraint_names.push_back(std::move(name));
    e.constraints.push_back(g.a);
    e.constraint_gradients.push_back(derivative(g));
  };
  const double mscale = std::max(1.0, con.condition21_margin);
  Jet g21(-INFINITY);
  for (int c : cases_) {
    const auto& d = jet_designs[c];
    g21 = std::max(g21, (con.condition21_margin - control::condition21_margin(d, d.k1_0, d.k2_0)) / mscale);
  }
  add("condition21", g21);
  if (con.condition21_along_run) {
    Jet g(-INFINITY);
    for (int j = 0; j < n; ++j)
      if (plants_[j % np].scored)
        g = std::max(g, (con.condition21_margin - slots[j].margin_min) / mscale);
    add("condition21_along_run", g);
  }
  // combine: dominance scores max(worst cost - 1, worst peak excess): < 0 when every (case,
  // mode) costs less than the reference and no peak reaches its limit.
  if (obj.dominance) total -= 1.0;
  const auto names = problem_.coordinates();
  for (size_t k = 0; k < cases_.size(); ++k)
    for (int m = 0; m < nm; ++m)
      for (int i = 0; i < problem_.dof(); ++i) {
        const int first = static_cast<int>(k * nm + m) * np;
        bool limited = false;
        Jet g(-INFINITY);
        for (int p = 0; p < np; ++p) {
          const double lim = plants_[p].scored ? peak_limit(first + p, i) : 0.0;
          if (!(lim > 0)) continue;
          limited = true;
          const Jet excess = slots[first + p].peak_u(i) / lim - 1.0;
          g = std::max(g, excess);
          if (obj.dominance && counts(first + p)) total = std::max(total, excess);
        }
        if (!limited || obj.dominance) continue;  // dominance scores the peaks instead
        add("peak_u:" + problem_.cases[cases_[k]].name + ":" +
                std::string(sim::to_string(modes[m])) + ":" + names[i], g);
      }
  e.objective = total.a;
  if (gradient) e.gradient = derivative(total);
  if (con.no_divergence) {
    double g = 0;
    for (const Slot& s : slots)
      if (s.diverged) g += 2.0 - s.t_fail / horizon;
    add("no_divergence", Jet(g));
  }
  if (!gradient) e.constraint_gradients.clear();
  return e;
}

}  // namespace sltune::eval

#include "sltune/eval/evaluator.hpp"

#include <ceres/jet.h>
#include <omp.h>

#include <algorithm>
#include <limits>

#include "sltune/error.hpp"

namespace sltune::eval {
namespace {

using Jet = sim::Jet8;
constexpr int kD = control::Design<double>::kSize;

/// A job's result as Jets whose lanes are the gradient parameters (zero derivative part when
/// no gradient was asked for).
struct Slot {
  Jet cost;
  VecX<Jet> peak_u;
  Jet margin_min;
  bool diverged = false;
  double t_fail = 0;
  VecX<double> ise;
};

Jet widen(double x) { return Jet(x); }
Jet widen(const Jet& x) { return x; }
Jet widen(const sim::Jet4& x) {
  Jet j(x.a);
  j.v.head<4>() = x.v;
  return j;
}

template <typename T>
Slot to_slot(const sim::RolloutResult<T>& r, const Objective& obj, double scale, double horizon) {
  Slot s;
  s.cost = widen(rollout_cost(r, obj, scale, horizon));
  s.peak_u.resize(r.peak_u.size());
  s.ise.resize(r.whole.ise.size());
  for (int i = 0; i < r.peak_u.size(); ++i) {
    s.peak_u(i) = widen(r.peak_u(i));
    s.ise(i) = value_of(r.whole.ise(i));
  }
  s.margin_min = widen(r.margin_min);
  s.diverged = r.diverged;
  s.t_fail = r.diverged ? r.t_fail : 0;
  return s;
}

/// `d` with derivative lane j on parameter free[j].
template <class J>
control::Design<J> seeded(const control::Design<double>& d, const std::vector<int>& free) {
  control::Design<J> dj = d.cast<J>();
  for (size_t j = 0; j < free.size(); ++j) dj[free[j]].v[static_cast<int>(j)] = 1.0;
  return dj;
}

/// The value of x, and its derivatives in the first `nf` lanes (none for a double).
void put(double x, double* r, double* row, int nf) {
  *r = x;
  if (row != nullptr) std::fill(row, row + nf, 0.0);
}
template <class J>
void put(const J& x, double* r, double* row, int nf) {
  *r = x.a;
  if (row != nullptr)
    for (int q = 0; q < nf; ++q) row[q] = x.v[q];
}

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
  for (const auto& c : problem.cases) grids_.push_back(sim::make_grid(c, problem.settings));
  values_ = plan(false);
  gradients_ = plan(true);
}

void Evaluator::set_gradient_parameters(std::vector<int> free) {
  SLTUNE_DEMAND(!free.empty() && free.size() <= static_cast<size_t>(kD));
  free_ = std::move(free);
}

Evaluator::Plan Evaluator::plan(bool gradient) const {
  const int nm = static_cast<int>(spec_.objective.modes.size()), np = static_cast<int>(plants_.size());
  const size_t width = static_cast<size_t>(sim::batch_width());
  Plan pl;
  std::vector<int> batch;
  auto flush = [&] {
    if (batch.empty()) return;
    pl.items.push_back({static_cast<int>(pl.order.size()), static_cast<int>(batch.size()), false});
    pl.order.insert(pl.order.end(), batch.begin(), batch.end());
    batch.clear();
  };
  // Batches are formed by job index alone, so every plant's lane, and its result, is the same
  // for any thread count. With gradients, each scored job runs alone with Jets.
  for (int km = 0; km < static_cast<int>(cases_.size()) * nm; ++km) {
    for (int p = 0; p < np; ++p) {
      const int j = km * np + p;
      if (gradient && plants_[p].scored) {
        pl.items.push_back({static_cast<int>(pl.order.size()), 1, true});
        pl.order.push_back(j);
        continue;
      }
      batch.push_back(j);
      if (batch.size() == width) flush();
    }
    flush();
  }
  return pl;
}

int Evaluator::window() const {
  return (problem_.settings.steps + kWindows - 1) / kWindows;
}

template <class JetFn, class BatchFn>
void Evaluator::for_items(const Plan& pl, JetFn&& jet, BatchFn&& batch) const {
  const int nm = static_cast<int>(spec_.objective.modes.size()), np = static_cast<int>(plants_.size());
  const int n = static_cast<int>(pl.items.size());
#pragma omp parallel for schedule(dynamic) num_threads(threads_)
  for (int it = 0; it < n; ++it) {
    const Item& item = pl.items[it];
    const int j0 = pl.order[item.first];
    sim::SimSettings set = problem_.settings;
    set.mode = spec_.objective.modes[(j0 / np) % nm];
    const int c = cases_[j0 / (nm * np)];
    std::visit(
        [&](const auto& nominal) {
          using P = std::decay_t<decltype(nominal)>;
          const int* jobs = pl.order.data() + item.first;
          if (item.jet) {
            const int p = jobs[0] % np;
            jet(jobs[0], std::get<P>(plants_[p].plant), nominal, scenario(c, p), grids_[c], set, c);
            return;
          }
          const P* truths[sim::kMaxBatchWidth];
          const sim::Scenario* scenarios[sim::kMaxBatchWidth];
          for (int l = 0; l < item.count; ++l) {
            truths[l] = &std::get<P>(plants_[jobs[l] % np].plant);
            scenarios[l] = &scenario(c, jobs[l] % np);
          }
          batch(jobs, item.count, truths, scenarios, nominal, grids_[c], set, c);
        },
        problem_.nominal);
  }
}

int Evaluator::jobs() const {
  return static_cast<int>(cases_.size() * spec_.objective.modes.size() * plants_.size());
}

const sim::Scenario& Evaluator::scenario(int c, int plant) const {
  return scaled_.empty() ? problem_.cases[c] : scaled_[c][plant];
}

void Evaluator::set_reference(const std::vector<control::Design<double>>& reference) {
  const double f = spec_.constraints.peak_u_relative;
  const Evaluation e = run(reference, false);
  reference_converged_.assign(jobs(), 1);
  reference_peak_u_.clear();
  reference_cost_.assign(jobs(), 0.0);
  for (const JobOutcome& j : e.jobs)
    for (int i = 0; i < problem_.dof(); ++i) reference_peak_u_.push_back(j.peak_u(i));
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
        reference_cost_[first + p] = j.cost * scale;  // unnormalised: at the scale it was run
        if (j.diverged || !plants_[p].scored) continue;
        for (int i = 0; i < n; ++i) largest[i] = std::max(largest[i], j.peak_u(i));
        cost += j.cost * scale;
        ++converged;
      }
      for (int p = 0; p < np && f > 0; ++p) {
        const JobOutcome& j = e.jobs[first + p];
        if (!plants_[p].scored) continue;
        const bool own_plant = spec_.constraints.peak_u_per_plant || plants_[p].included;
        for (int i = 0; i < n; ++i) {
          const bool own = own_plant && !j.diverged;
          const double ref = f * (1.0 - kPeakLimitInset) * (own ? j.peak_u(i) : largest[i]);
          double& lim = peak_limit_[(first + p) * n + i];
          if (ref > 0) lim = lim > 0 ? std::min(lim, ref) : ref;
        }
      }
      if (spec_.objective.normalise_by_reference && converged > 0 && cost > 0)
        scale = cost / converged;
    }
  }
}

std::vector<double> Evaluator::peak_ratios(const Evaluation& e) const {
  SLTUNE_DEMAND(!reference_peak_u_.empty() && static_cast<int>(e.jobs.size()) == jobs());
  const int n = problem_.dof(), np = static_cast<int>(plants_.size());
  std::vector<double> out;
  for (int first = 0; first < jobs(); first += np)
    for (int i = 0; i < n; ++i) {
      double a = 0, b = 0;
      bool any = false;
      for (int j = first; j < first + np; ++j) {
        if (!plants_[j - first].scored || !reference_converged_[j] || e.jobs[j].diverged) continue;
        a = std::max(a, e.jobs[j].peak_u(i));
        b = std::max(b, reference_peak_u_[static_cast<size_t>(j) * n + i]);
        any = true;
      }
      out.push_back(any && b > 0 ? a / b : std::numeric_limits<double>::quiet_NaN());
    }
  return out;
}

void Evaluator::scale_peak_limits(const std::vector<double>& factor) {
  const int n = problem_.dof(), np = static_cast<int>(plants_.size());
  SLTUNE_DEMAND(static_cast<int>(factor.size()) * np == jobs() * n);
  for (int j = 0; j < jobs(); ++j)
    for (int i = 0; i < n; ++i) peak_limit_[static_cast<size_t>(j) * n + i] *= factor[(j / np) * n + i];
}

int Evaluator::residuals_per_job() const {
  const int n = problem_.dof();
  return sim::num_windows(problem_.settings, window()) * 2 * n + n;
}

int Evaluator::num_residuals() const { return jobs() * residuals_per_job(); }

void Evaluator::residuals(const control::Design<double>& design, double* r,
                          double* jacobian) const {
  const Objective& obj = spec_.objective;
  const int nm = static_cast<int>(obj.modes.size()), np = static_cast<int>(plants_.size());
  const int n = problem_.dof(), per = residuals_per_job(), nf = static_cast<int>(free_.size());
  const int nw = sim::num_windows(problem_.settings, window()), per_window = 2 * n;
  double wsum = 0;
  for (int cc : cases_) wsum += obj.case_weight.empty() ? 1.0 : obj.case_weight[cc];
  // Job j's residuals from its rollout `res` and windows `win`.
  auto fill = [&](int j, const auto& res, const auto* win) {
    using S = std::decay_t<decltype(res.final_k1)>;
    const int c = cases_[j / (nm * np)], m = (j / np) % nm, p = j % np;
    double* rj = r + static_cast<size_t>(j) * per;
    double* Jj = jacobian == nullptr ? nullptr : jacobian + static_cast<size_t>(j) * per * nf;
    auto row = [&](int i) { return Jj == nullptr ? nullptr : Jj + static_cast<size_t>(i) * nf; };
    for (int i = 0; i < per; ++i) put(0.0, rj + i, row(i), nf);
    const double scale = scale_[c * nm + m];
    const double w = (obj.case_weight.empty() ? 1.0 : obj.case_weight[c]) / (wsum * nm * scored_);
    if (res.diverged) {
      rj[0] = std::sqrt(2.0 * w * value_of(rollout_cost(res, obj, scale, problem_.settings.horizon())));
      return;
    }
    if (!plants_[p].scored) return;
    for (int k = 0; k < nw * per_window; ++k) {
      const int i = k % per_window;
      const double weight = 2.0 * w * (i < n ? obj.error_weight[i] : obj.effort_weight[i - n]) / scale;
      using std::sqrt;
      const S x = weight * win[k];
      if (value_of(x) > 0) put(S(sqrt(x)), rj + k, row(k), nf);
    }
    for (int i = 0; i < n; ++i) {
      const double lim = peak_limit(j, i);
      if (lim > 0 && value_of(res.peak_u(i)) > lim)
        put(S(std::sqrt(2.0 * w * obj.divergence_penalty) * (res.peak_u(i) / lim - 1.0)),
            rj + nw * per_window + i, row(nw * per_window + i), nf);
    }
  };
  const control::Design<Jet> d8 = seeded<Jet>(design, free_);
  const control::Design<sim::Jet4> d4 =
      nf <= 4 ? seeded<sim::Jet4>(design, free_) : control::Design<sim::Jet4>{};
  const int win_len = window();
  auto jet = [&](int j, const auto& truth, const auto& nominal, const sim::Scenario& sc,
                 const sim::CaseGrid& g, const sim::SimSettings& set, int) {
    auto go = [&](const auto& d) {
      using J = std::decay_t<decltype(d.k1d)>;
      std::vector<J> win(static_cast<size_t>(nw) * per_window);
      fill(j, sim::rollout_fast(truth, nominal, sc, g, set, d, false, win.data(), win_len),
           win.data());
    };
    if (nf <= 4)
      go(d4);
    else
      go(d8);
  };
  auto batch = [&](const int* jobs, int count, const auto* const* truths,
                   const sim::Scenario* const* sc, const auto& nominal, const sim::CaseGrid& g,
                   const sim::SimSettings& set, int) {
    std::vector<double> win(static_cast<size_t>(count) * nw * per_window);
    sim::RolloutResult<double> out[sim::kMaxBatchWidth];
    sim::rollout_batch(truths, sc, count, nominal, g, set, design, false, out, win.data(), win_len);
    for (int l = 0; l < count; ++l)
      fill(jobs[l], out[l], win.data() + static_cast<size_t>(l) * nw * per_window);
  };
  for_items(jacobian == nullptr ? values_ : gradients_, jet, batch);
  rollouts_ += jobs();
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
  auto derivative = [&](const Jet& j) {
    std::vector<double> g(kD, 0.0);
    for (size_t q = 0; q < free_.size(); ++q) g[free_[q]] = j.v[static_cast<int>(q)];
    return g;
  };
  std::vector<control::Design<Jet>> jet_designs;
  std::vector<control::Design<sim::Jet4>> jet4_designs;
  const bool four = free_.size() <= 4;
  for (const auto& d : designs) {
    jet_designs.push_back(seeded<Jet>(d, free_));
    jet4_designs.push_back(four ? seeded<sim::Jet4>(d, free_) : control::Design<sim::Jet4>{});
  }
  auto slot = [&](int j, const auto& result) {
    const int c = cases_[j / (nm * np)], m = (j / np) % nm;
    slots[j] = to_slot(result, spec_.objective, scale_[c * nm + m], horizon);
  };
  auto jet = [&](int j, const auto& truth, const auto& nominal, const sim::Scenario& sc,
                 const sim::CaseGrid& g, const sim::SimSettings& set, int c) {
    if (four)
      slot(j, sim::rollout_fast(truth, nominal, sc, g, set, jet4_designs[c]));
    else
      slot(j, sim::rollout_fast(truth, nominal, sc, g, set, jet_designs[c]));
  };
  auto batch = [&](const int* jobs, int count, const auto* const* truths,
                   const sim::Scenario* const* sc, const auto& nominal, const sim::CaseGrid& g,
                   const sim::SimSettings& set, int c) {
    sim::RolloutResult<double> out[sim::kMaxBatchWidth];
    sim::rollout_batch(truths, sc, count, nominal, g, set, designs[c], false, out);
    for (int l = 0; l < count; ++l) slot(jobs[l], out[l]);
  };
  for_items(gradient ? gradients_ : values_, jet, batch);
  rollouts_ += n;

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
      if (obj.worst_case && !obj.dominance) {
        e.terms.push_back(w * a.a);
        if (gradient) e.term_gradients.push_back(derivative(w * a));
      }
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
  // Do no harm against the reference in the tail (costs compared unnormalised: the reference's
  // were taken before set_reference rescaled the cases).
  const bool ref = !reference_cost_.empty();
  for (size_t k = 0; k < cases_.size() && ref; ++k)
    for (int m = 0; m < nm; ++m) {
      const int first = static_cast<int>(k * nm + m) * np;
      const std::string cm = problem_.cases[cases_[k]].name + ":" + std::string(sim::to_string(modes[m]));
      const double scale = scale_[cases_[k] * nm + m];
      Jet worst(-INFINITY);
      double ref_worst = 0;
      for (int p = 0; p < np; ++p) {
        const int j = first + p;
        if (!plants_[p].scored || !reference_converged_[j]) continue;
        worst = std::max(worst, slots[j].cost);
        ref_worst = std::max(ref_worst, reference_cost_[j]);
      }
      if (con.worst_cost_relative > 0 && ref_worst > 0)
        add("worst_cost:" + cm, worst * (scale / ref_worst) - con.worst_cost_relative);
    }
  e.objective = total.a;
  if (gradient) e.gradient = derivative(total);
  if (con.no_divergence) {
    double g = 0;
    for (const Slot& s : slots)
      if (s.diverged) g += 2.0 - s.t_fail / horizon;
    // Each diverged run adds 2 - t_fail/T >= 1, so met exactly when none diverges; -0.5 rather
    // than 0 then, because a constraint held at 0 with zero gradient looks active to an
    // optimiser and stalls conservative ones (MMA, CCSAQ: any step would break it).
    add("no_divergence", Jet(g - 0.5));
  }
  if (!gradient) e.constraint_gradients.clear();
  return e;
}

}  // namespace sltune::eval

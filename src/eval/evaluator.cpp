#include "sltune/eval/evaluator.hpp"

#include <ceres/jet.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "sltune/error.hpp"
#include "sltune/eval/cluster.hpp"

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

constexpr double kInf = std::numeric_limits<double>::infinity();

/// What the reduction needs of one block's jobs: sums taken in job order, first largest values,
/// and the few per-job values a constraint sums (diverged runs) or sorts (the CVaR tail).
struct Partial {
  Jet sum{0.0}, worst{-kInf}, margin{-kInf}, worst_cost{-kInf}, sq{0.0};
  int diverged = 0, converged_both = 0;
  std::vector<std::pair<int, Jet>> top;  ///< cvar: (plant, cost) of the costliest, largest first
  std::vector<Jet> peak, dom;            ///< per coordinate: largest peak excess (dom: counted jobs)
  std::vector<char> limited;
  std::vector<double> ratio, ratio_ref;  ///< per coordinate: largest peak of e, of the reference
  std::vector<double> t_fail;            ///< of the diverged runs, in job order
};

void pack(cluster::Buffer& b, const Jet& x, bool d) {
  b.put(x.a);
  if (d) b.put_array(x.v.data(), Jet::DIMENSION);
}
Jet unpack_jet(cluster::Buffer& b, bool d) {
  Jet x(b.get<double>());
  if (d) b.get_array(x.v.data(), Jet::DIMENSION);
  return x;
}

void pack(cluster::Buffer& b, const Partial& q, bool d) {
  for (const Jet* x : {&q.sum, &q.worst, &q.margin, &q.worst_cost, &q.sq}) pack(b, *x, d);
  for (int x : {q.diverged, q.converged_both}) b.put(x);
  b.put(q.top.size());
  for (const auto& [p, x] : q.top) {
    b.put(p);
    pack(b, x, d);
  }
  for (size_t i = 0; i < q.peak.size(); ++i) {
    pack(b, q.peak[i], d);
    pack(b, q.dom[i], d);
    b.put(q.limited[i]);
    b.put(q.ratio[i]);
    b.put(q.ratio_ref[i]);
  }
  b.put(q.t_fail.size());
  b.put_array(q.t_fail.data(), q.t_fail.size());
}

Partial unpack_partial(cluster::Buffer& b, bool d, int dof) {
  Partial q;
  for (Jet* x : {&q.sum, &q.worst, &q.margin, &q.worst_cost, &q.sq}) *x = unpack_jet(b, d);
  for (int* x : {&q.diverged, &q.converged_both}) *x = b.get<int>();
  q.top.resize(b.get<size_t>());
  for (auto& [p, x] : q.top) {
    p = b.get<int>();
    x = unpack_jet(b, d);
  }
  for (int i = 0; i < dof; ++i) {
    q.peak.push_back(unpack_jet(b, d));
    q.dom.push_back(unpack_jet(b, d));
    q.limited.push_back(b.get<char>());
    q.ratio.push_back(b.get<double>());
    q.ratio_ref.push_back(b.get<double>());
  }
  q.t_fail.resize(b.get<size_t>());
  b.get_array(q.t_fail.data(), q.t_fail.size());
  return q;
}

void pack(cluster::Buffer& b, const JobOutcome& o) {
  for (int x : {o.case_index, o.mode_index, o.plant, static_cast<int>(o.diverged)}) b.put(x);
  for (double x : {o.cost, o.t_fail, o.margin_min}) b.put(x);
  b.put_array(o.ise.data(), o.ise.size());
  b.put_array(o.peak_u.data(), o.peak_u.size());
}

JobOutcome unpack_outcome(cluster::Buffer& b, int dof) {
  JobOutcome o;
  for (int* x : {&o.case_index, &o.mode_index, &o.plant}) *x = b.get<int>();
  o.diverged = b.get<int>() != 0;
  for (double* x : {&o.cost, &o.t_fail, &o.margin_min}) *x = b.get<double>();
  o.ise.resize(dof);
  o.peak_u.resize(dof);
  b.get_array(o.ise.data(), dof);
  b.get_array(o.peak_u.data(), dof);
  return o;
}

/// Cost-ordered (largest first, ties by job order) `v` cut to its first `m`. Sorted by index:
/// std::stable_sort's scratch buffer ignores the 64-byte alignment of an AVX-512 Jet.
void keep_largest(std::vector<std::pair<int, Jet>>& v, size_t m) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return v[x].second.a > v[y].second.a; });
  std::vector<std::pair<int, Jet>> kept;
  for (size_t k = 0; k < std::min(m, order.size()); ++k) kept.push_back(v[order[k]]);
  v = std::move(kept);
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
  count_jobs();
}

void Evaluator::count_jobs() {
  const int np = static_cast<int>(plants_.size());
  counted_.assign(jobs(), 0);
  fallback_.assign(jobs() / np, 1);
  cost_jobs_.assign(jobs() / np, 0);
  for (int j = 0; j < jobs(); ++j) {
    counted_[j] = plants_[j % np].scored &&
                  (!spec_.objective.dominance || reference_converged_.empty() || reference_converged_[j]);
    if (counted_[j]) fallback_[j / np] = 0;
  }
  for (int j = 0; j < jobs(); ++j)
    cost_jobs_[j / np] += fallback_[j / np] ? plants_[j % np].scored : counted_[j];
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
  // Batches are formed by job index alone, within a block, so every plant's lane, and its
  // result, is the same for any thread or rank count. With gradients, each scored job runs
  // alone with Jets.
  for (int km = 0; km < static_cast<int>(cases_.size()) * nm; ++km) {
    for (int p0 = 0; p0 < np; p0 += kBlockPlants) {
      const int p1 = std::min(np, p0 + kBlockPlants);
      for (int p = p0; p < p1; ++p) {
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
      pl.block_job.push_back(km * np + p1);
      pl.block_item.push_back(static_cast<int>(pl.items.size()));
    }
  }
  return pl;
}

std::pair<int, int> Evaluator::blocks_of(const Plan& pl, int rank) {
  const long nb = pl.blocks(), nr = cluster::size();
  return {static_cast<int>(nb * rank / nr), static_cast<int>(nb * (rank + 1) / nr)};
}

std::string Evaluator::share(std::vector<control::Design<double>>& designs) {
  std::string failed;
  static bool fault_fired = false;
  if (const std::string fault = cluster::injected_fault(); !fault.empty() && !fault_fired) {
    fault_fired = true;
    if (fault == "abort") std::abort();
    if (fault == "point")  // this rank's optimiser off rank 0's path by one ulp
      designs[0].k1d = std::nextafter(designs[0].k1d, INFINITY);
    else
      failed = "injected fault (SLTUNE_FAULT_RANK=" + std::to_string(cluster::rank()) + ")";
  }
  if (!cluster::distributed()) return failed;
  cluster::Buffer b;
  for (const auto& d : designs)
    for (int k = 0; k < kD; ++k) b.put(d[k]);
  const std::vector<char> mine = b.bytes;
  cluster::broadcast(b);
  if (b.bytes != mine && failed.empty())
    failed = "its optimiser asked for another point than rank 0's (every rank must run the same "
             "build on the same kind of machine)";
  for (auto& d : designs)
    for (int k = 0; k < kD; ++k) d[k] = b.get<double>();
  return failed;
}

int Evaluator::window() const {
  return (problem_.settings.steps + kWindows - 1) / kWindows;
}

template <class JetFn, class BatchFn>
void Evaluator::for_items(const Plan& pl, int first, int last, JetFn&& jet, BatchFn&& batch) const {
  const int nm = static_cast<int>(spec_.objective.modes.size()), np = static_cast<int>(plants_.size());
#pragma omp parallel for schedule(dynamic) num_threads(threads_)
  for (int it = first; it < last; ++it) {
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
  const Evaluation e = run(reference, false, true);
  reference_converged_.assign(jobs(), 1);
  reference_peak_u_.clear();
  reference_cost_.assign(jobs(), 0.0);
  reference_worst_.assign(jobs() / static_cast<int>(plants_.size()), 0.0);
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
        double& worst = reference_worst_[first / np];
        worst = std::max(worst, reference_cost_[first + p]);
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
  count_jobs();
}

std::vector<double> Evaluator::peak_ratios(const Evaluation& e) const {
  SLTUNE_DEMAND(!reference_peak_u_.empty() && !e.peak_ratio.empty());
  return e.peak_ratio;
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

void Evaluator::residuals(const control::Design<double>& asked, double* r,
                          double* jacobian) const {
  std::vector<control::Design<double>> shared{asked};
  const std::string failed = share(shared);
  const control::Design<double>& design = shared[0];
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
  const Plan& pl = jacobian == nullptr ? values_ : gradients_;
  const int b0 = blocks_of(pl, cluster::rank()).first, b1 = blocks_of(pl, cluster::rank()).second;
  if (failed.empty()) for_items(pl, pl.block_item[b0], pl.block_item[b1], jet, batch);
  rollouts_ += jobs();
  if (!cluster::distributed() && failed.empty()) return;
  // Every rank's rows (its jobs are consecutive) on every rank: Ceres needs them all.
  const size_t values_per_job = static_cast<size_t>(per) * (jacobian == nullptr ? 1 : 1 + nf);
  cluster::Buffer mine;
  const int j0 = pl.block_job[b0], j1 = pl.block_job[b1];
  mine.put_array(r + static_cast<size_t>(j0) * per, static_cast<size_t>(j1 - j0) * per);
  if (jacobian != nullptr)
    mine.put_array(jacobian + static_cast<size_t>(j0) * per * nf, static_cast<size_t>(j1 - j0) * per * nf);
  std::vector<cluster::Buffer> all = cluster::allgather(mine, failed);
  for (int q = 0; q < cluster::size(); ++q) {
    const int a = pl.block_job[blocks_of(pl, q).first], z = pl.block_job[blocks_of(pl, q).second];
    SLTUNE_DEMAND(all[q].bytes.size() == static_cast<size_t>(z - a) * values_per_job * sizeof(double));
    all[q].get_array(r + static_cast<size_t>(a) * per, static_cast<size_t>(z - a) * per);
    if (jacobian != nullptr)
      all[q].get_array(jacobian + static_cast<size_t>(a) * per * nf, static_cast<size_t>(z - a) * per * nf);
  }
}

Evaluation Evaluator::evaluate(const control::Design<double>& design, bool gradient,
                               bool outcomes) const {
  return run(std::vector<control::Design<double>>(problem_.cases.size(), design), gradient, outcomes);
}

Evaluation Evaluator::evaluate_per_case(const std::vector<control::Design<double>>& designs) const {
  SLTUNE_DEMAND(designs.size() == problem_.cases.size());
  return run(designs, false, true);
}

Evaluation Evaluator::run(std::vector<control::Design<double>> designs, bool gradient,
                          bool outcomes) const {
  const std::string failed = share(designs);
  const auto& modes = spec_.objective.modes;
  const int nm = static_cast<int>(modes.size()), np = static_cast<int>(plants_.size());
  const int n = jobs(), dof = problem_.dof();
  const double horizon = problem_.settings.horizon();
  const Plan& pl = gradient ? gradients_ : values_;
  const int b0 = blocks_of(pl, cluster::rank()).first, b1 = blocks_of(pl, cluster::rank()).second;
  const int j0 = pl.block_job[b0];
  std::vector<Slot> slots(pl.block_job[b1] - j0);  // this rank's jobs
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
    slots[j - j0] = to_slot(result, spec_.objective, scale_[c * nm + m], horizon);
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
  if (failed.empty()) for_items(pl, pl.block_item[b0], pl.block_item[b1], jet, batch);
  rollouts_ += n;

  const Objective& obj = spec_.objective;
  const Constraints& con = spec_.constraints;
  const double mscale = std::max(1.0, con.condition21_margin);
  const bool cvar = obj.aggregation.kind == AggKind::kCvar;
  const bool ref = !reference_cost_.empty();
  // Job j enters the cost: counted, or every scored one where none of its (case, mode) is.
  auto in_cost = [&](int j) { return fallback_[j / np] ? plants_[j % np].scored : counted_[j] != 0; };
  auto cvar_count = [&](int g) {
    const double k = static_cast<double>(cost_jobs_[g]);
    return std::clamp<size_t>(static_cast<size_t>(std::ceil((1.0 - obj.aggregation.param) * k - 1e-9)),
                              1, cost_jobs_[g]);
  };

  // This rank's blocks reduced, each over its jobs in order.
  auto partial = [&](int b) {
    Partial q;
    q.peak.assign(dof, Jet(-kInf));
    q.dom.assign(dof, Jet(-kInf));
    q.limited.assign(dof, 0);
    q.ratio.assign(dof, 0.0);
    q.ratio_ref.assign(dof, 0.0);
    for (int j = pl.block_job[b]; j < pl.block_job[b + 1]; ++j) {
      const Slot& s = slots[j - j0];
      if (in_cost(j)) {
        q.sum += s.cost;
        if (s.cost.a > q.worst.a) q.worst = s.cost;
        if (cvar) q.top.push_back({j % np, s.cost});
      }
      if (s.diverged) {
        ++q.diverged;
        q.t_fail.push_back(s.t_fail);
      }
      if (!plants_[j % np].scored) continue;
      if (con.condition21_along_run)
        q.margin = std::max(q.margin, Jet((con.condition21_margin - s.margin_min) / mscale));
      for (int i = 0; i < dof; ++i) {
        const double lim = peak_limit(j, i);
        if (!(lim > 0)) continue;
        q.limited[i] = 1;
        const Jet excess = s.peak_u(i) / lim - 1.0;
        q.peak[i] = std::max(q.peak[i], excess);
        if (obj.dominance && counted_[j]) q.dom[i] = std::max(q.dom[i], excess);
      }
      if (!ref || !reference_converged_[j]) continue;
      q.worst_cost = std::max(q.worst_cost, s.cost);
      if (s.diverged) continue;
      ++q.converged_both;
      for (int i = 0; i < dof; ++i) {
        q.ratio[i] = std::max(q.ratio[i], s.peak_u(i).a);
        q.ratio_ref[i] = std::max(q.ratio_ref[i], reference_peak_u_[static_cast<size_t>(j) * dof + i]);
      }
    }
    if (cvar) keep_largest(q.top, cvar_count(pl.block_job[b] / np));
    return q;
  };
  auto outcome = [&](int j) {
    const Slot& s = slots[j - j0];
    JobOutcome o;
    o.case_index = cases_[j / (nm * np)];
    o.mode_index = (j / np) % nm;
    o.plant = j % np;
    o.cost = s.cost.a;
    o.diverged = s.diverged;
    o.t_fail = s.t_fail;
    o.ise = s.ise;
    o.peak_u.resize(dof);
    for (int i = 0; i < dof; ++i) o.peak_u(i) = s.peak_u(i).a;
    o.margin_min = s.margin_min.a;
    return o;
  };
  Evaluation e;
  std::vector<Partial> parts;
  if (!cluster::distributed()) {
    cluster::allgather({}, failed);  // throws if it failed
    for (int b = b0; b < b1; ++b) parts.push_back(partial(b));
    for (int j = j0; outcomes && j < pl.block_job[b1]; ++j) e.jobs.push_back(outcome(j));
  } else {  // every rank's partials (and outcomes), in block order, on every rank
    cluster::Buffer mine;
    for (int b = b0; b < b1; ++b) pack(mine, partial(b), gradient);
    for (int j = j0; outcomes && j < pl.block_job[b1]; ++j) pack(mine, outcome(j));
    std::vector<cluster::Buffer> all = cluster::allgather(mine, failed);
    for (int q = 0; q < cluster::size(); ++q) {
      const int a = blocks_of(pl, q).first, z = blocks_of(pl, q).second;
      for (int b = a; b < z; ++b) parts.push_back(unpack_partial(all[q], gradient, dof));
      for (int j = pl.block_job[a]; outcomes && j < pl.block_job[z]; ++j)
        e.jobs.push_back(unpack_outcome(all[q], dof));
      SLTUNE_DEMAND(all[q].done());
    }
  }
  // The blocks of (case, mode) g: [first_block[g], first_block[g + 1]).
  std::vector<int> first_block;
  for (int b = 0; b < pl.blocks(); ++b)
    if (pl.block_job[b] % np == 0) first_block.push_back(b);
  first_block.push_back(pl.blocks());
  auto sum_of = [&](int g, Jet Partial::*field) {
    Jet s = parts[first_block[g]].*field;
    for (int b = first_block[g] + 1; b < first_block[g + 1]; ++b) s += parts[b].*field;
    return s;
  };
  const int groups = n / np;
  if (obj.aggregation.kind == AggKind::kMeanStd) {
    // The spread about each (case, mode)'s mean: a second round, block by block.
    std::vector<Jet> mu;
    for (int g = 0; g < groups; ++g) mu.push_back(sum_of(g, &Partial::sum) / static_cast<double>(cost_jobs_[g]));
    cluster::Buffer sq;
    for (int b = b0; b < b1; ++b) {
      Jet& v = parts[b].sq;
      const int g = pl.block_job[b] / np;
      for (int j = pl.block_job[b]; j < pl.block_job[b + 1]; ++j)
        if (in_cost(j)) v += (slots[j - j0].cost - mu[g]) * (slots[j - j0].cost - mu[g]);
      if (cluster::distributed()) pack(sq, v, gradient);
    }
    if (cluster::distributed()) {
      int b = 0;
      for (auto& q : cluster::allgather(sq))
        while (!q.done()) parts[b++].sq = unpack_jet(q, gradient);
    }
  }

  // Fixed-order reduction of the blocks.
  Jet total(0.0);
  double weight = 0;
  for (size_t k = 0; k < cases_.size(); ++k) {
    const int c = cases_[k];
    const double w = obj.case_weight.empty() ? 1.0 : obj.case_weight[c];
    for (int m = 0; m < nm; ++m) {
      const int g = static_cast<int>(k) * nm + m;
      const double count = static_cast<double>(cost_jobs_[g]);
      Jet a;
      switch (obj.aggregation.kind) {
        case AggKind::kMean:
          a = sum_of(g, &Partial::sum) / count;
          break;
        case AggKind::kWorst:
          a = parts[first_block[g]].worst;
          for (int b = first_block[g] + 1; b < first_block[g + 1]; ++b)
            if (parts[b].worst.a > a.a) a = parts[b].worst;
          break;
        case AggKind::kCvar: {
          std::vector<std::pair<int, Jet>> top;
          for (int b = first_block[g]; b < first_block[g + 1]; ++b)
            top.insert(top.end(), parts[b].top.begin(), parts[b].top.end());
          const size_t keep = cvar_count(g);
          keep_largest(top, keep);
          Jet tail(0.0);
          for (const auto& t : top) tail += t.second;
          a = tail / static_cast<double>(keep);
          break;
        }
        case AggKind::kMeanStd: {
          using std::sqrt;
          const Jet mu = sum_of(g, &Partial::sum) / count;
          const Jet var = sum_of(g, &Partial::sq) / count;
          a = var.a > 0 ? Jet(mu + obj.aggregation.param * sqrt(var)) : mu;
          break;
        }
      }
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
  for (const Partial& q : parts) e.diverged += q.diverged;

  // Constraints, each g <= 0 when met, scaled to be O(1).
  auto add = [&](std::string name, const Jet& g) {
    e.constraint_names.push_back(std::move(name));
    e.constraints.push_back(g.a);
    e.constraint_gradients.push_back(derivative(g));
  };
  Jet g21(-INFINITY);
  for (int c : cases_) {
    const auto& d = jet_designs[c];
    g21 = std::max(g21, (con.condition21_margin - control::condition21_margin(d, d.k1_0, d.k2_0)) / mscale);
  }
  add("condition21", g21);
  if (con.condition21_along_run) {
    Jet g(-INFINITY);
    for (const Partial& q : parts) g = std::max(g, q.margin);
    add("condition21_along_run", g);
  }
  // combine: dominance scores max(worst cost - 1, worst peak excess): < 0 when every (case,
  // mode) costs less than the reference and no peak reaches its limit.
  if (obj.dominance) total -= 1.0;
  const auto names = problem_.coordinates();
  for (size_t k = 0; k < cases_.size(); ++k)
    for (int m = 0; m < nm; ++m)
      for (int i = 0; i < dof; ++i) {
        const int g = static_cast<int>(k) * nm + m;
        bool limited = false;
        Jet worst(-INFINITY);
        for (int b = first_block[g]; b < first_block[g + 1]; ++b) {
          limited = limited || parts[b].limited[i];
          worst = std::max(worst, parts[b].peak[i]);
          if (obj.dominance) total = std::max(total, parts[b].dom[i]);
        }
        if (!limited || obj.dominance) continue;  // dominance scores the peaks instead
        add("peak_u:" + problem_.cases[cases_[k]].name + ":" +
                std::string(sim::to_string(modes[m])) + ":" + names[i], worst);
      }
  // Do no harm against the reference in the tail (costs compared unnormalised: the reference's
  // were taken before set_reference rescaled the cases).
  for (size_t k = 0; k < cases_.size() && ref && con.worst_cost_relative > 0; ++k)
    for (int m = 0; m < nm; ++m) {
      const int g = static_cast<int>(k) * nm + m;
      if (!(reference_worst_[g] > 0)) continue;
      Jet worst(-INFINITY);
      for (int b = first_block[g]; b < first_block[g + 1]; ++b) worst = std::max(worst, parts[b].worst_cost);
      add("worst_cost:" + problem_.cases[cases_[k]].name + ":" + std::string(sim::to_string(modes[m])),
          worst * (scale_[cases_[k] * nm + m] / reference_worst_[g]) - con.worst_cost_relative);
    }
  e.objective = total.a;
  if (gradient) e.gradient = derivative(total);
  if (con.no_divergence) {
    double g = 0;
    for (const Partial& q : parts)
      for (double t : q.t_fail) g += 2.0 - t / horizon;
    // Each diverged run adds 2 - t_fail/T >= 1, so met exactly when none diverges; -0.5 rather
    // than 0 then, because a constraint held at 0 with zero gradient looks active to an
    // optimiser and stalls conservative ones (MMA, CCSAQ: any step would break it).
    add("no_divergence", Jet(g - 0.5));
  }
  if (!reference_peak_u_.empty())
    for (int g = 0; g < groups; ++g)
      for (int i = 0; i < dof; ++i) {
        double a = 0, b = 0;
        int both = 0;
        for (int q = first_block[g]; q < first_block[g + 1]; ++q) {
          a = std::max(a, parts[q].ratio[i]);
          b = std::max(b, parts[q].ratio_ref[i]);
          both += parts[q].converged_both;
        }
        e.peak_ratio.push_back(both > 0 && b > 0 ? a / b : std::numeric_limits<double>::quiet_NaN());
      }
  if (!gradient) e.constraint_gradients.clear();
  return e;
}

}  // namespace sltune::eval

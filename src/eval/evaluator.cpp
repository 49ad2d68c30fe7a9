#include "sltune/eval/evaluator.hpp"

#include <ceres/jet.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "evaluator_state.hpp"
#include "sltune/error.hpp"
#include "sltune/eval/cluster.hpp"

namespace sltune::eval {
namespace {

using detail::EvaluatorState;
using detail::Jet;
using detail::kDesignSize;
using Designs = std::vector<control::Design<double>>;

Jet widen(double x) { return Jet(x); }
Jet widen(const Jet& x) { return x; }
Jet widen(const sim::Jet4& x) {
  Jet j(x.a);
  j.v.head<4>() = x.v;
  return j;
}

template <typename T>
detail::JobResult job_result(const sim::RolloutResult<T>& r, const Objective& obj, double scale,
                             double horizon) {
  detail::JobResult s;
  s.cost = widen(rollout_cost(r, obj, scale, horizon));
  s.peak_u.resize(r.peak_u.size());
  s.q_min.resize(r.peak_u.size());
  s.q_max.resize(r.peak_u.size());
  s.peak_qd.resize(r.peak_u.size());
  s.ise.resize(r.whole.ise.size());
  for (int i = 0; i < r.peak_u.size(); ++i) {
    s.peak_u(i) = widen(r.peak_u(i));
    s.q_min(i) = widen(r.q_min(i));
    s.q_max(i) = widen(r.q_max(i));
    s.peak_qd(i) = widen(r.peak_qd(i));
    s.ise(i) = value_of(r.whole.ise(i));
  }
  s.margin_min = widen(r.margin_min);
  s.sampled_margin = widen(r.sampled_margin_min);
  s.bandwidth_margin = widen(r.bandwidth_margin_min);
  T sq(0.0);
  for (int i = 0; i < r.settled.sum_sq.size(); ++i) sq += r.settled.sum_sq(i);
  using std::sqrt;
  s.settled_rms = r.settled.samples > 0 && value_of(sq) > 0
                      ? widen(sqrt(sq / static_cast<double>(r.settled.samples)))
                      : Jet(0.0);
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

/// Designs with derivative lanes on the gradient parameters: as Jet8, and with at most 4 of
/// them also as Jet4, which the rollouts then use (half the lanes).
struct SeededDesigns {
  SeededDesigns(const Designs& designs, const std::vector<int>& free) : use_jet4(free.size() <= 4) {
    for (const auto& d : designs) {
      jet8.push_back(seeded<Jet>(d, free));
      jet4.push_back(use_jet4 ? seeded<sim::Jet4>(d, free) : control::Design<sim::Jet4>{});
    }
  }

  bool use_jet4;
  std::vector<control::Design<Jet>> jet8;
  std::vector<control::Design<sim::Jet4>> jet4;
};

/// Rank 0's `designs` on every rank; what makes this rank's evaluation fail, or "".
std::string share_designs(Designs& designs) {
  std::string failed = cluster::inject_fault(designs[0].k1d);
  if (!cluster::distributed()) return failed;
  cluster::Buffer b;
  for (const auto& d : designs)
    for (int k = 0; k < kDesignSize; ++k) b.put(d[k]);
  const std::vector<char> mine = b.bytes;
  cluster::broadcast(b);
  if (b.bytes != mine && failed.empty())
    failed =
        "its optimiser asked for another point than rank 0's (every rank must run the same "
        "build on the same kind of machine)";
  for (auto& d : designs)
    for (int k = 0; k < kDesignSize; ++k) d[k] = b.get<double>();
  return failed;
}

/// Runs the jobs of blocks [share.first, share.last) of `plan` into `results` (indexed from
/// share.first_job).
void simulate_chunk(const EvaluatorState& st, const detail::Plan& plan, const detail::Share& share,
                    const Designs& designs, const SeededDesigns& seeds, double horizon,
                    std::vector<detail::JobResult>& results, double* seconds) {
  auto store = [&](int j, const auto& r) {
    results[j - share.first_job] = job_result(r, st.spec.objective, st.scale_of(j), horizon);
  };
  auto run = [&](const auto& b) {
    if (b.jet) {
      auto with = [&](const auto& d) {
        store(b.jobs[0],
              sim::rollout_fast(*b.truths[0], *b.nominal, *b.scenarios[0], *b.grid, b.settings, d));
      };
      if (seeds.use_jet4)
        with(seeds.jet4[b.c]);
      else
        with(seeds.jet8[b.c]);
      return;
    }
    sim::RolloutResult<double> out[sim::kMaxBatchWidth];
    sim::rollout_batch(b.truths, b.scenarios, b.count, *b.nominal, *b.grid, b.settings,
                       designs[b.c], false, out);
    for (int l = 0; l < b.count; ++l) store(b.jobs[l], out[l]);
  };
  detail::run_items(st.in, plan, share, st.threads, st.places, run, seconds);
}

/// Blocks per chunk of a rank's share: its results are reduced, then dropped, before the next
/// chunk runs, so an evaluation's memory does not grow with the plants (~4 MB of results).
constexpr int kChunkBlocks = 512;

/// Runs this rank's jobs of `plan` chunk by chunk into `reduction`; over MPI, with the time
/// each of its blocks took.
void simulate(const EvaluatorState& st, const detail::Plan& plan, const detail::Share& share,
              const Designs& designs, const SeededDesigns& seeds, detail::Reduction& reduction) {
  const double horizon = st.problem().settings.horizon();
  std::vector<detail::JobResult> results;
  std::vector<double> seconds;
  for (int b = share.first; b < share.last; b += kChunkBlocks) {
    const int e = std::min(share.last, b + kChunkBlocks);
    const detail::Share chunk{b, e, plan.block_job[b], plan.block_job[e]};
    results.resize(chunk.last_job - chunk.first_job);
    seconds.assign(plan.block_item[e] - plan.block_item[b], 0.0);
    simulate_chunk(st, plan, chunk, designs, seeds, horizon, results,
                   cluster::distributed() ? seconds.data() : nullptr);
    reduction.add(chunk, results, seconds);
  }
}

/// Where a job's residuals go: rows [j x per, (j + 1) x per) of r and, with a Jacobian, of it
/// (nf entries a row); per job, its windows' error and effort terms, then a hinge per coordinate
/// on its peak |u| and, with joint limits, one per coordinate on its excursion past them and,
/// with velocity limits, one per coordinate on its peak |q'| past them.
struct ResidualWriter {
  ResidualWriter(const EvaluatorState& st_in, double* r_in, double* jacobian_in)
      : st(st_in),
        r(r_in),
        jacobian(jacobian_in),
        nf(static_cast<int>(st.free.size())),
        window((st.problem().settings.steps + Evaluator::kWindows - 1) / Evaluator::kWindows),
        windows(sim::num_windows(st.problem().settings, window)),
        per_window(2 * st.dof()),
        hinges(st.dof() * (1 + !st.spec.constraints.joint_lower.empty() +
                           !st.spec.constraints.velocity_limit.empty())),
        per(windows * per_window + hinges) {
    for (int c : st.cases)
      wsum += st.spec.objective.case_weight.empty() ? 1.0 : st.spec.objective.case_weight[c];
  }

  /// Job j's residuals from its rollout `res` and windows `win`.
  template <class R, class W>
  void operator()(int j, const R& res, const W* win) const {
    using S = std::decay_t<decltype(res.final_k1)>;
    using std::sqrt;
    const Objective& obj = st.spec.objective;
    const int n = st.dof(), c = st.places[j / st.in.size()].c;
    double* rj = r + static_cast<size_t>(j) * per;
    double* jj = jacobian == nullptr ? nullptr : jacobian + static_cast<size_t>(j) * per * nf;
    auto row = [&](int i) { return jj == nullptr ? nullptr : jj + static_cast<size_t>(i) * nf; };
    for (int i = 0; i < per; ++i) set(0.0, rj + i, row(i));
    const double scale = st.scale_of(j);
    const double w =
        (obj.case_weight.empty() ? 1.0 : obj.case_weight[c]) / (wsum * st.modes() * st.scored);
    if (res.diverged) {
      rj[0] = std::sqrt(2.0 * w *
                        value_of(rollout_cost(res, obj, scale, st.problem().settings.horizon())));
      return;
    }
    if (!st.plant(j).scored) return;
    for (int k = 0; k < windows * per_window; ++k) {
      const int i = k % per_window;
      const double weight =
          2.0 * w * (i < n ? obj.error_weight[i] : obj.effort_weight[i - n]) / scale;
      const S x = weight * win[k];
      if (value_of(x) > 0) set(S(sqrt(x)), rj + k, row(k));
    }
    for (int i = 0; i < n; ++i) {
      const double lim = st.limit(j, i);
      if (lim > 0 && value_of(res.peak_u(i)) > lim)
        set(S(std::sqrt(2.0 * w * obj.divergence_penalty) * (res.peak_u(i) / lim - 1.0)),
            rj + windows * per_window + i, row(windows * per_window + i));
    }
    const Constraints& con = st.spec.constraints;
    int at = windows * per_window + n;
    auto hinge = [&](const S& x, int k) {
      if (value_of(x) > 0) set(S(std::sqrt(2.0 * w * obj.divergence_penalty) * x), rj + k, row(k));
    };
    if (!con.joint_lower.empty()) {
      for (int i = 0; i < n; ++i)
        hinge(con.joint_excursion(i, res.q_min(i), res.q_max(i)) / con.joint_range(i), at + i);
      at += n;
    }
    if (!con.velocity_limit.empty())
      for (int i = 0; i < n; ++i) hinge(con.speed_excess(i, res.peak_qd(i)), at + i);
  }

  /// The value of x, and its derivatives in the first nf lanes (none for a double).
  void set(double x, double* value, double* derivatives) const {
    *value = x;
    if (derivatives != nullptr) std::fill(derivatives, derivatives + nf, 0.0);
  }
  template <class J>
  void set(const J& x, double* value, double* derivatives) const {
    *value = x.a;
    if (derivatives != nullptr)
      for (int q = 0; q < nf; ++q) derivatives[q] = x.v[q];
  }

  const EvaluatorState& st;
  double* r;
  double* jacobian;
  int nf, window, windows, per_window, hinges, per;
  double wsum = 0;
};

/// Every rank's rows (its jobs are consecutive) on every rank: Ceres needs them all.
void gather_rows(const detail::Plan& plan, const detail::Share& mine, const ResidualWriter& out,
                 const std::string& failed) {
  const size_t per = out.per, nf = out.jacobian == nullptr ? 0 : out.nf;
  cluster::Buffer rows;
  const size_t j0 = mine.first_job, jobs = mine.last_job - mine.first_job;
  rows.put_array(out.r + j0 * per, jobs * per);
  if (nf > 0) rows.put_array(out.jacobian + j0 * per * nf, jobs * per * nf);
  std::vector<cluster::Buffer> all = cluster::allgather(rows, failed);
  for (int q = 0; q < cluster::size(); ++q) {
    const detail::Share theirs = plan.share(q);
    const size_t a = theirs.first_job, count = theirs.last_job - theirs.first_job;
    SLTUNE_DEMAND(all[q].bytes.size() == count * per * (1 + nf) * sizeof(double));
    all[q].get_array(out.r + a * per, count * per);
    if (nf > 0) all[q].get_array(out.jacobian + a * per * nf, count * per * nf);
  }
}

void require_one_per_case(const EvaluatorState& st, const Designs& designs, const char* where) {
  if (designs.size() != st.problem().cases.size())
    throw ArgumentError(std::string(where) + ": " + std::to_string(designs.size()) +
                        " designs, expected one per problem case (" +
                        std::to_string(st.problem().cases.size()) + ")");
}

/// The relative peak limits of group g: f x the reference's peak on the same plant (per plant,
/// or on an included plant where it converged), else f x its largest over the group.
void limit_peaks(EvaluatorState& st, const Evaluation& e, int g,
                 const std::vector<double>& largest) {
  const double f = st.spec.constraints.peak_u_relative;
  if (!(f > 0)) return;
  const int np = st.in.size(), n = st.dof(), first = g * np;
  for (int p = 0; p < np; ++p) {
    const JobOutcome& j = e.jobs[first + p];
    if (!st.in.plants[p].limited) continue;
    const bool on_this_plant =
        (st.spec.constraints.peak_u_per_plant || st.in.plants[p].included) && !j.diverged;
    for (int i = 0; i < n; ++i) {
      const double ref = f * (1.0 - kPeakLimitInset) * (on_this_plant ? j.peak_u(i) : largest[i]);
      double& lim = st.peak_limit[static_cast<size_t>(first + p) * n + i];
      if (ref > 0) lim = lim > 0 ? std::min(lim, ref) : ref;
    }
  }
}

/// Group g's reference runs in `e`: per job converged and cost, the group's costliest converged
/// scored job, its peak limits (over the limited jobs) and, with normalise_by_reference, its
/// case scale.
void learn_group(EvaluatorState& st, const Evaluation& e, int g) {
  const int np = st.in.size(), n = st.dof(), first = g * np;
  double& scale = st.scale[st.places[g].c * st.modes() + g % st.modes()];
  double cost = 0;
  int converged = 0;
  std::vector<double> largest(n, 0.0);
  for (int p = 0; p < np; ++p) {
    const JobOutcome& j = e.jobs[first + p];
    st.reference.converged[first + p] = !j.diverged;
    st.reference.cost[first + p] = j.cost * scale;  // unnormalised: at the scale it was run
    if (j.diverged || !st.in.plants[p].limited) continue;
    for (int i = 0; i < n; ++i) largest[i] = std::max(largest[i], j.peak_u(i));
    if (!st.in.plants[p].scored) continue;
    st.reference.worst[g] = std::max(st.reference.worst[g], st.reference.cost[first + p]);
    cost += j.cost * scale;
    ++converged;
  }
  limit_peaks(st, e, g, largest);
  if (st.spec.objective.normalise_by_reference && converged > 0 && cost > 0)
    scale = cost / converged;
}

}  // namespace

namespace detail {

EvaluatorState::EvaluatorState(const sim::Problem& problem, const EvalSpec& spec_in,
                               std::vector<PlantSample> plants, std::vector<int> cases_in,
                               int threads_in)
    : in(problem, std::move(plants)),
      spec(spec_in),
      cases(std::move(cases_in)),
      threads(threads_in > 0 ? threads_in : omp_get_max_threads()) {
  const int nc = static_cast<int>(problem.cases.size());
  if (cases.empty())
    for (int c = 0; c < nc; ++c) cases.push_back(c);
  for (int c : cases)
    if (c < 0 || c >= nc)
      throw ArgumentError("Evaluator: case index " + std::to_string(c) +
                          " out of range, expected 0 to " + std::to_string(nc - 1));
  if (in.plants.empty()) throw ArgumentError("Evaluator: no plants, expected at least one");
  if (spec.objective.modes.empty())
    throw ArgumentError("Evaluator: no modes in the objective, expected at least one");
  const Constraints& con = spec.constraints;
  in.sampled_gain = con.sampled_gain_margin;
  in.bandwidth = 2 * std::numbers::pi * con.bandwidth_hz;
  const size_t n = static_cast<size_t>(dof());
  if (!con.joint_lower.empty() || !con.joint_upper.empty()) {
    if (con.joint_lower.size() != n || con.joint_upper.size() != n)
      throw ArgumentError("Evaluator: joint limits for " + std::to_string(con.joint_lower.size()) +
                          " and " + std::to_string(con.joint_upper.size()) +
                          " coordinates, expected " + std::to_string(n) + " each");
    for (size_t i = 0; i < n; ++i)
      if (!(con.joint_lower[i] < con.joint_upper[i]))
        throw ArgumentError("Evaluator: joint limits of coordinate " + std::to_string(i) +
                            " have lower >= upper, expected lower < upper");
  }
  scored = static_cast<int>(std::count_if(in.plants.begin(), in.plants.end(),
                                          [](const PlantSample& p) { return p.scored; }));
  if (scored == 0)
    throw ArgumentError("Evaluator: none of the " + std::to_string(in.size()) +
                        " plants is scored, expected at least one");
  // Case weights of this evaluator's cases; all zero (e.g. tuning one case of weight 0) means
  // equal weights.
  double wsum = 0;
  for (int c : cases)
    wsum += spec.objective.case_weight.empty() ? 1.0 : spec.objective.case_weight[c];
  if (!(wsum > 0)) spec.objective.case_weight.clear();
  for (const auto& c : problem.cases)
    for (int m = 0; m < modes(); ++m)
      scale.push_back(case_scale(problem, c, spec.objective.error_weight));
  for (int c : cases)
    for (sim::Mode m : spec.objective.modes) places.push_back({c, m});
  const auto& lim = spec.constraints.peak_u;
  peak_limit.reserve(static_cast<size_t>(jobs()) * dof());
  for (int j = 0; j < jobs(); ++j)
    for (int i = 0; i < dof(); ++i) peak_limit.push_back(lim.empty() ? 0.0 : lim[i]);
  std::vector<char> limited_plants;  // the Jets: every plant a cost or a limit differentiates
  for (const PlantSample& p : in.plants) limited_plants.push_back(p.limited);
  values = Plan(groups(), in.size());
  gradients = Plan(groups(), in.size(), limited_plants);
  count_jobs();
}

double EvaluatorState::scale_of(int job) const {
  const int g = job / in.size();
  return scale[places[g].c * modes() + g % modes()];
}

void EvaluatorState::count_jobs() {
  const int np = in.size();
  counted.assign(jobs(), 0);
  fallback.assign(groups(), 1);
  cost_jobs.assign(groups(), 0);
  for (int j = 0; j < jobs(); ++j) {
    counted[j] = plant(j).scored && (!spec.objective.dominance || reference.converged.empty() ||
                                     reference.converged[j]);
    if (counted[j]) fallback[j / np] = 0;
  }
  for (int j = 0; j < jobs(); ++j)
    cost_jobs[j / np] += fallback[j / np] ? plant(j).scored : counted[j];
}

}  // namespace detail

double evaluation_bytes(const sim::Problem& problem, long plants) {
  // A heap block costs its size rounded up to 16 bytes, plus 16, at least 32.
  auto block = [](double bytes) { return std::max(32.0, 16.0 * std::ceil(bytes / 16.0) + 16.0); };
  const double n = problem.dof();
  const double parameters = std::visit(  // a URDF plant's, on the heap
      [&](const auto& p) {
        if constexpr (requires { p.p.size(); })
          return block(static_cast<double>(p.p.size() * sizeof(p.p[0])));
        else
          return 0.0;
      },
      problem.truth);
  // The sample, its label ("validation:123456") and its parameters.
  const double plant = sizeof(PlantSample) + block(24) + parameters;
  const double job = 8 * n + 1 + 8 * n + 8 + 8 + 1 +  // peak limits; reference runs; counted
                     4 + 12 + 4 + 12 + 8 +            // the two plans: order, items, blocks
                     sizeof(Jet) +                    // mean_std: the cost, for its second round
                     sizeof(JobOutcome);              // an outcome (its vectors inline)
  return static_cast<double>(plants) *
         (plant + 2.0 * static_cast<double>(problem.cases.size()) * job);
}

bool Evaluation::feasible(double tol) const {
  return std::all_of(constraints.begin(), constraints.end(), [&](double g) { return g <= tol; });
}

Evaluator::Evaluator(const sim::Problem& problem, const EvalSpec& spec,
                     std::vector<PlantSample> plants, std::vector<int> cases, int threads)
    : state_(std::make_unique<EvaluatorState>(problem, spec, std::move(plants), std::move(cases),
                                              threads)) {}

Evaluator::~Evaluator() = default;

const std::vector<int>& Evaluator::gradient_parameters() const { return state_->free; }
const std::vector<PlantSample>& Evaluator::plants() const { return state_->in.plants; }
const std::vector<int>& Evaluator::cases() const { return state_->cases; }
int Evaluator::jobs() const { return state_->jobs(); }
int Evaluator::threads() const { return state_->threads; }
long Evaluator::rollouts() const { return state_->rollouts.load(); }
int Evaluator::substeps(int c, sim::Mode mode) const { return state_->in.grid(c, mode).substeps; }
double Evaluator::peak_limit(int job, int i) const { return state_->limit(job, i); }

void Evaluator::set_gradient_parameters(std::vector<int> free) {
  if (free.empty() || free.size() > static_cast<size_t>(kDesignSize))
    throw ArgumentError("Evaluator::set_gradient_parameters: " + std::to_string(free.size()) +
                        " parameters, expected 1 to " + std::to_string(kDesignSize));
  for (int k : free)
    if (k < 0 || k >= kDesignSize)
      throw ArgumentError("Evaluator::set_gradient_parameters: parameter index " +
                          std::to_string(k) + ", expected 0 to " + std::to_string(kDesignSize - 1));
  state_->free = std::move(free);
}

Evaluation Evaluator::evaluate(const control::Design<double>& design, bool gradient,
                               bool outcomes) const {
  return run(Designs(state_->problem().cases.size(), design), gradient, outcomes);
}

Evaluation Evaluator::evaluate_per_case(const Designs& designs) const {
  require_one_per_case(*state_, designs, "Evaluator::evaluate_per_case");
  return run(designs, false, true);
}

Evaluation Evaluator::run(Designs designs, bool gradient, bool outcomes) const {
  const EvaluatorState& st = *state_;
  const std::string failed = share_designs(designs);
  const detail::Plan& plan = gradient ? st.gradients : st.values;
  const detail::Share mine = plan.share(cluster::rank());
  const SeededDesigns seeds(designs, st.free);
  Evaluation e;
  detail::Reduction reduction(st, plan, mine, gradient, outcomes ? &e.jobs : nullptr);
  if (failed.empty()) simulate(st, plan, mine, designs, seeds, reduction);
  st.rollouts += st.jobs();
  const std::vector<detail::Summary> groups = reduction.finish(failed);
  fold_objective(st, groups, gradient, e);
  add_constraints(st, groups, seeds.jet8, e);
  if (!gradient) e.constraint_gradients.clear();
  return e;
}

int Evaluator::num_residuals() const {
  return state_->jobs() * ResidualWriter(*state_, nullptr, nullptr).per;
}

void Evaluator::residuals(const control::Design<double>& asked, double* r, double* jacobian) const {
  const EvaluatorState& st = *state_;
  Designs shared{asked};
  const std::string failed = share_designs(shared);
  const control::Design<double>& design = shared[0];
  const ResidualWriter out(st, r, jacobian);
  const SeededDesigns seeds(shared, st.free);
  const int per_job = out.windows * out.per_window;
  const detail::Plan& plan = jacobian == nullptr ? st.values : st.gradients;
  const detail::Share mine = plan.share(cluster::rank());
  auto run = [&](const auto& b) {
    if (b.jet) {
      auto with = [&](const auto& d) {
        using J = std::decay_t<decltype(d.k1d)>;
        std::vector<J> win(static_cast<size_t>(per_job));
        out(b.jobs[0],
            sim::rollout_fast(*b.truths[0], *b.nominal, *b.scenarios[0], *b.grid, b.settings, d,
                              false, win.data(), out.window),
            win.data());
      };
      if (seeds.use_jet4)
        with(seeds.jet4[0]);
      else
        with(seeds.jet8[0]);
      return;
    }
    std::vector<double> win(static_cast<size_t>(b.count) * per_job);
    sim::RolloutResult<double> res[sim::kMaxBatchWidth];
    sim::rollout_batch(b.truths, b.scenarios, b.count, *b.nominal, *b.grid, b.settings, design,
                       false, res, win.data(), out.window);
    for (int l = 0; l < b.count; ++l)
      out(b.jobs[l], res[l], win.data() + static_cast<size_t>(l) * per_job);
  };
  if (failed.empty()) detail::run_items(st.in, plan, mine, st.threads, st.places, run);
  st.rollouts += st.jobs();
  if (!cluster::distributed() && failed.empty()) return;
  gather_rows(plan, mine, out, failed);
}

void Evaluator::set_reference(const Designs& reference) {
  require_one_per_case(*state_, reference, "Evaluator::set_reference");
  const Evaluation e = run(reference, false, true);
  EvaluatorState& st = *state_;
  st.reference.converged.assign(st.jobs(), 1);
  st.reference.cost.assign(st.jobs(), 0.0);
  st.reference.worst.assign(st.groups(), 0.0);
  st.reference.peak_u.clear();
  st.reference.settled_rms.clear();
  st.reference.peak_u.reserve(static_cast<size_t>(st.jobs()) * st.dof());
  st.reference.settled_rms.reserve(st.jobs());
  for (const JobOutcome& j : e.jobs) {
    for (int i = 0; i < st.dof(); ++i) st.reference.peak_u.push_back(j.peak_u(i));
    st.reference.settled_rms.push_back(j.settled_rms);
  }
  for (int g = 0; g < st.groups(); ++g) learn_group(st, e, g);
  st.count_jobs();
}

std::vector<double> Evaluator::peak_ratios(const Evaluation& e) const {
  if (state_->reference.empty())
    throw ArgumentError("Evaluator::peak_ratios: no reference yet, expected set_reference first");
  if (e.peak_ratio.empty())
    throw ArgumentError(
        "Evaluator::peak_ratios: an evaluation without peak ratios, expected one made after "
        "set_reference");
  return e.peak_ratio;
}

void Evaluator::scale_peak_limits(const std::vector<double>& factor) {
  EvaluatorState& st = *state_;
  const int n = st.dof(), np = st.in.size();
  if (static_cast<int>(factor.size()) != st.groups() * n)
    throw ArgumentError(
        "Evaluator::scale_peak_limits: " + std::to_string(factor.size()) +
        " factors, expected one per (case, mode, coordinate): " + std::to_string(st.groups() * n));
  for (int j = 0; j < st.jobs(); ++j)
    for (int i = 0; i < n; ++i)
      st.peak_limit[static_cast<size_t>(j) * n + i] *= factor[(j / np) * n + i];
}

}  // namespace sltune::eval

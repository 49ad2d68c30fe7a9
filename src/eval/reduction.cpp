// The fixed-shape reduction of an evaluation: this rank's jobs summarised block by block as
// they are run, the blocks of each group merged pairwise in a tree whose shape follows the
// group's block count alone, every rank's partial trees gathered and completed in that shape,
// and the groups' summaries folded into the objective by the aggregation rule of objective.hpp.
#include <algorithm>
#include <map>
#include <optional>
#include <span>
#include <tuple>

#include "evaluator_state.hpp"
#include "sltune/error.hpp"

namespace sltune::eval::detail {
namespace {

/// `next` (the jobs right after those of `into`) merged into `into`: the cost's part by its
/// aggregation's rule, sums added, first largest values kept (std::max keeps the first of
/// equals), failure times concatenated.
void merge(Summary& into, const Summary& next, const EvaluatorState& st, int group) {
  merge(st.spec.objective.aggregation, into.cost, next.cost,
        static_cast<size_t>(st.cost_jobs[group]));
  into.margin = std::max(into.margin, next.margin);
  into.sampled = std::max(into.sampled, next.sampled);
  into.bandwidth = std::max(into.bandwidth, next.bandwidth);
  into.worst_cost = std::max(into.worst_cost, next.worst_cost);
  into.diverged += next.diverged;
  into.converged_both += next.converged_both;
  for (int i = 0; i < st.dof(); ++i) {
    into.excess[i] = std::max(into.excess[i], next.excess[i]);
    into.counted_excess[i] = std::max(into.counted_excess[i], next.counted_excess[i]);
    into.limited[i] = into.limited[i] || next.limited[i];
    into.excursion[i] = std::max(into.excursion[i], next.excursion[i]);
    into.speed[i] = std::max(into.speed[i], next.speed[i]);
    into.peak[i] = std::max(into.peak[i], next.peak[i]);
    into.reference_peak[i] = std::max(into.reference_peak[i], next.reference_peak[i]);
  }
  into.settled_rms += next.settled_rms;
  into.reference_rms += next.reference_rms;
  into.t_fail.insert(into.t_fail.end(), next.t_fail.begin(), next.t_fail.end());
}

void merge(Jet& into, const Jet& next, const EvaluatorState&, int) { into += next; }

/// Appends block `index` of group `group` to a rank's nodes, in block order, merging the last
/// two while they are siblings: what is left are the largest whole subtrees of its blocks.
template <class T>
void push(std::vector<Node<T>>& nodes, int group, int index, T value, const EvaluatorState& st) {
  nodes.push_back({group, 0, index, std::move(value)});
  while (nodes.size() >= 2) {
    Node<T>& a = nodes[nodes.size() - 2];
    const Node<T>& b = nodes.back();
    if (a.group != b.group || a.level != b.level || a.index % 2 != 0 || b.index != a.index + 1)
      break;
    merge(a.value, b.value, st, a.group);
    ++a.level;
    a.index /= 2;
    nodes.pop_back();
  }
}

/// Every group's root from the nodes of every rank (which cover each group's blocks once):
/// a node that came in is taken as it is, any other merged from its children in the same shape.
template <class T>
std::vector<T> roots(const std::vector<Node<T>>& nodes, const Plan& plan,
                     const EvaluatorState& st) {
  std::map<std::tuple<int, int, int>, const T*> have;
  for (const Node<T>& n : nodes) have[{n.group, n.level, n.index}] = &n.value;
  std::vector<T> out;
  for (int g = 0; g < st.groups(); ++g) {
    const int count = plan.group_blocks(g);
    auto value = [&](auto&& self, int level, int index) -> std::optional<T> {
      if ((static_cast<long>(index) << level) >= count) return std::nullopt;
      if (auto it = have.find({g, level, index}); it != have.end()) return *it->second;
      SLTUNE_DEMAND(level > 0);  // every block came in
      std::optional<T> left = self(self, level - 1, 2 * index);
      if (std::optional<T> right = self(self, level - 1, 2 * index + 1))
        merge(*left, *right, st, g);
      return left;
    };
    int top = 0;
    while ((1 << top) < count) ++top;
    out.push_back(*value(value, top, 0));
  }
  return out;
}

/// Every rank's nodes on every rank, in rank order (this rank's alone without MPI); with
/// `seconds` (this rank's blocks' times), every block's time in block order into it.
template <class T>
std::vector<Node<T>> gather_nodes(std::vector<Node<T>> mine, bool gradient,
                                  const std::string& failed,
                                  std::vector<double>* seconds = nullptr) {
  cluster::Buffer out;
  if (cluster::distributed()) {
    pack(out, mine, gradient);
    if (seconds != nullptr) pack(out, *seconds);
  }
  std::vector<cluster::Buffer> from = cluster::allgather(out, failed);  // throws if one failed
  if (!cluster::distributed()) return mine;
  std::vector<Node<T>> all;
  if (seconds != nullptr) seconds->clear();
  for (cluster::Buffer& b : from) {
    for (Node<T>& n : unpack<std::vector<Node<T>>>(b, gradient)) all.push_back(std::move(n));
    if (seconds == nullptr) continue;
    for (double t : unpack<std::vector<double>>(b)) seconds->push_back(t);
  }
  return all;
}

/// The summary of jobs [first, last) (one block), `results` indexed from job `offset`.
Summary summarise(const EvaluatorState& st, int first, int last, const JobResult* results,
                  int offset) {
  const Constraints& con = st.spec.constraints;
  const double mscale = std::max(1.0, con.condition21_margin);
  const int dof = st.dof();
  Summary q;
  q.excess.assign(dof, Jet(-kInf));
  q.counted_excess.assign(dof, Jet(-kInf));
  q.limited.assign(dof, 0);
  q.excursion.assign(dof, Jet(-kInf));
  q.speed.assign(dof, Jet(-kInf));
  q.peak.assign(dof, 0.0);
  q.reference_peak.assign(dof, 0.0);
  for (int j = first; j < last; ++j) {
    const JobResult& s = results[j - offset];
    if (st.in_cost(j)) add_value(st.spec.objective.aggregation, q.cost, s.cost);
    if (s.diverged) {
      ++q.diverged;
      q.t_fail.push_back(s.t_fail);
    }
    if (!st.plant(j).limited) continue;
    if (con.condition21_along_run)
      q.margin = std::max(q.margin, Jet((con.condition21_margin - s.margin_min) / mscale));
    if (std::isfinite(s.sampled_margin.a)) q.sampled = std::max(q.sampled, Jet(-s.sampled_margin));
    if (std::isfinite(s.bandwidth_margin.a))
      q.bandwidth = std::max(q.bandwidth, Jet(-s.bandwidth_margin));
    for (int i = 0; i < dof && !con.joint_lower.empty(); ++i)
      q.excursion[i] = std::max(
          q.excursion[i], Jet(con.joint_excursion(i, s.q_min(i), s.q_max(i)) / con.joint_range(i)));
    for (int i = 0; i < dof; ++i)
      if (con.limits_velocity(i))
        q.speed[i] = std::max(q.speed[i], con.speed_excess(i, s.peak_qd(i)));
    for (int i = 0; i < dof; ++i) {
      const double lim = st.limit(j, i);
      if (!(lim > 0)) continue;
      q.limited[i] = 1;
      const Jet excess = s.peak_u(i) / lim - 1.0;
      q.excess[i] = std::max(q.excess[i], excess);
      if (st.spec.objective.dominance && st.counted[j])
        q.counted_excess[i] = std::max(q.counted_excess[i], excess);
    }
    if (st.reference.empty() || !st.reference.converged[j]) continue;
    const bool scored = st.plant(j).scored;
    if (scored) q.worst_cost = std::max(q.worst_cost, s.cost);
    if (s.diverged) continue;
    ++q.converged_both;
    if (scored) {
      q.settled_rms += s.settled_rms;
      q.reference_rms += st.reference.settled_rms[j];
    }
    for (int i = 0; i < dof; ++i) {
      q.peak[i] = std::max(q.peak[i], s.peak_u(i).a);
      q.reference_peak[i] =
          std::max(q.reference_peak[i], st.reference.peak_u[static_cast<size_t>(j) * dof + i]);
    }
  }
  close_block(st.spec.objective.aggregation, q.cost, st.cost_jobs[first / st.in.size()]);
  return q;
}

JobOutcome outcome(const EvaluatorState& st, int j, const JobResult& s) {
  const int np = st.in.size();
  JobOutcome o;
  o.case_index = st.places[j / np].c;
  o.mode_index = (j / np) % st.modes();
  o.plant = j % np;
  o.cost = s.cost.a;
  o.diverged = s.diverged;
  o.t_fail = s.t_fail;
  o.ise = s.ise;
  o.peak_u.resize(st.dof());
  for (int i = 0; i < st.dof(); ++i) o.peak_u(i) = s.peak_u(i).a;
  o.margin_min = s.margin_min.a;
  o.settled_rms = s.settled_rms.a;
  return o;
}

}  // namespace

Reduction::Reduction(const EvaluatorState& st_in, const Plan& plan_in, const Share& share_in,
                     bool gradient_in, std::vector<JobOutcome>* outcomes_in)
    : st(st_in), plan(plan_in), share(share_in), gradient(gradient_in), outcomes(outcomes_in) {
  // Reserved: at 10^6 plants a doubling vector of outcomes would hold ~1 GB it does not use.
  if (outcomes != nullptr) mine.reserve(share.last_job - share.first_job);
  if (st.spec.objective.aggregation.kind == AggKind::kMeanStd)
    costs.reserve(share.last_job - share.first_job);
}

void Reduction::add(const Share& chunk, const std::vector<JobResult>& results,
                    const std::vector<double>& item_seconds) {
  const int np = st.in.size();
  for (int b = chunk.first; b < chunk.last; ++b) {
    double t = 0;
    for (int it = plan.block_item[b]; it < plan.block_item[b + 1]; ++it)
      t += item_seconds[it - plan.block_item[chunk.first]];
    seconds.push_back(t);
    const int first = plan.block_job[b], g = first / np;
    push(nodes, g, b - plan.first_block[g],
         summarise(st, first, plan.block_job[b + 1], results.data(), chunk.first_job), st);
  }
  const bool mean_std = st.spec.objective.aggregation.kind == AggKind::kMeanStd;
  for (int j = chunk.first_job; j < chunk.last_job; ++j) {
    const JobResult& r = results[j - chunk.first_job];
    if (mean_std) costs.push_back(r.cost);
    if (outcomes != nullptr) mine.push_back(outcome(st, j, r));
  }
}

std::vector<Summary> Reduction::finish(const std::string& failed) {
  std::vector<Summary> groups =
      roots(gather_nodes(std::move(nodes), gradient, failed, &seconds), plan, st);
  if (cluster::distributed()) plan.balance(seconds);
  if (outcomes != nullptr && !cluster::distributed()) {
    *outcomes = std::move(mine);
  } else if (outcomes != nullptr) {
    cluster::Buffer out;
    for (const JobOutcome& o : mine) pack(out, o);
    outcomes->reserve(st.jobs());
    for (cluster::Buffer& b : cluster::allgather(out))
      while (!b.done()) outcomes->push_back(unpack<JobOutcome>(b));
  }
  if (st.spec.objective.aggregation.kind != AggKind::kMeanStd) return groups;
  // mean_std's second round: each block's spread about its group's mean, in the same trees.
  const int np = st.in.size();
  std::vector<Node<Jet>> spread;
  for (int b = share.first; b < share.last; ++b) {
    const int g = plan.block_job[b] / np;
    const Jet mu = groups[g].cost.sum / static_cast<double>(st.cost_jobs[g]);
    AggregationPart<Jet> part;
    for (int j = plan.block_job[b]; j < plan.block_job[b + 1]; ++j)
      if (st.in_cost(j)) add_spread(part, costs[j - share.first_job], mu);
    push(spread, g, b - plan.first_block[g], part.spread, st);
  }
  const std::vector<Jet> total = roots(gather_nodes(std::move(spread), gradient, ""), plan, st);
  for (int g = 0; g < st.groups(); ++g) groups[g].cost.spread = total[g];
  return groups;
}

std::vector<double> derivative(const Jet& x, const std::vector<int>& free) {
  std::vector<double> g(kDesignSize, 0.0);
  for (size_t q = 0; q < free.size(); ++q) g[free[q]] = x.v[static_cast<int>(q)];
  return g;
}

void fold_objective(const EvaluatorState& st, const std::vector<Summary>& groups, bool gradient,
                    Evaluation& e) {
  const Objective& obj = st.spec.objective;
  Jet total(0.0);
  double weight = 0;
  for (int g = 0; g < st.groups(); ++g) {
    const double w = obj.case_weight.empty() ? 1.0 : obj.case_weight[st.places[g].c];
    const Jet a =
        fold(obj.aggregation, std::span(&groups[g].cost, 1), static_cast<size_t>(st.cost_jobs[g]));
    e.case_mode_cost.push_back(a.a);
    if (obj.worst_case && !obj.dominance) {
      e.terms.push_back(w * a.a);
      if (gradient) e.term_gradients.push_back(derivative(w * a, st.free));
    }
    if (obj.worst_case) {
      total = g == 0 ? Jet(w * a) : std::max(total, Jet(w * a));
    } else {
      total += w * a;
      weight += w;
    }
  }
  if (!obj.worst_case) total /= weight;
  // dominance: max(worst cost - 1, worst peak excess), < 0 when every (case, mode) costs less
  // than the reference and no peak reaches its limit.
  if (obj.dominance) {
    total -= 1.0;
    for (int g = 0; g < st.groups(); ++g)
      for (int i = 0; i < st.dof(); ++i) total = std::max(total, groups[g].counted_excess[i]);
  }
  for (const Summary& q : groups) e.diverged += q.diverged;
  e.objective = total.a;
  if (gradient) e.gradient = derivative(total, st.free);
}

}  // namespace sltune::eval::detail

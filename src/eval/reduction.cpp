// The fixed-order reduction of an evaluation: this rank's jobs summarised block by block, every
// rank's blocks gathered in block order, and the blocks folded into the objective by the
// aggregation rule of objective.hpp.
#include <algorithm>

#include "evaluator_state.hpp"
#include "sltune/error.hpp"

namespace sltune::eval::detail {
namespace {

/// The summary of jobs [first, last) (one block), `results` indexed from job `offset`.
BlockSummary summarise(const EvaluatorState& st, int first, int last, const JobResult* results,
                       int offset, AggregationPart<Jet>& cost) {
  const Constraints& con = st.spec.constraints;
  const double mscale = std::max(1.0, con.condition21_margin);
  const int dof = st.dof();
  BlockSummary q;
  q.excess.assign(dof, Jet(-kInf));
  q.counted_excess.assign(dof, Jet(-kInf));
  q.limited.assign(dof, 0);
  q.excursion.assign(dof, Jet(-kInf));
  q.peak.assign(dof, 0.0);
  q.reference_peak.assign(dof, 0.0);
  for (int j = first; j < last; ++j) {
    const JobResult& s = results[j - offset];
    if (st.in_cost(j)) add_value(st.spec.objective.aggregation, cost, s.cost);
    if (s.diverged) {
      ++q.diverged;
      q.t_fail.push_back(s.t_fail);
    }
    if (!st.plant(j).scored) continue;
    if (con.condition21_along_run)
      q.margin = std::max(q.margin, Jet((con.condition21_margin - s.margin_min) / mscale));
    for (int i = 0; i < dof && !con.joint_lower.empty(); ++i)
      q.excursion[i] = std::max(
          q.excursion[i], Jet(con.joint_excursion(i, s.q_min(i), s.q_max(i)) / con.joint_range(i)));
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
    q.worst_cost = std::max(q.worst_cost, s.cost);
    if (s.diverged) continue;
    ++q.converged_both;
    q.settled_rms += s.settled_rms;
    q.reference_rms += st.reference.settled_rms[j];
    for (int i = 0; i < dof; ++i) {
      q.peak[i] = std::max(q.peak[i], s.peak_u(i).a);
      q.reference_peak[i] =
          std::max(q.reference_peak[i], st.reference.peak_u[static_cast<size_t>(j) * dof + i]);
    }
  }
  close_block(st.spec.objective.aggregation, cost, st.cost_jobs[first / st.in.size()]);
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

/// Every rank's blocks (and with `outcomes`, job outcomes) in block order on every rank.
Blocks gather(const EvaluatorState& st, const Plan& plan, const Share& share,
              const std::vector<JobResult>& results, bool gradient, const std::string& failed,
              std::vector<JobOutcome>* outcomes) {
  Blocks all;
  if (!cluster::distributed()) {
    cluster::allgather({}, failed);  // throws if it failed
    for (int b = share.first; b < share.last; ++b) {
      all.cost.emplace_back();
      all.summary.push_back(summarise(st, plan.block_job[b], plan.block_job[b + 1], results.data(),
                                      share.first_job, all.cost.back()));
    }
    for (int j = share.first_job; outcomes != nullptr && j < share.last_job; ++j)
      outcomes->push_back(outcome(st, j, results[j - share.first_job]));
    return all;
  }
  cluster::Buffer mine;
  for (int b = share.first; b < share.last; ++b) {
    AggregationPart<Jet> cost;
    const BlockSummary q = summarise(st, plan.block_job[b], plan.block_job[b + 1], results.data(),
                                     share.first_job, cost);
    pack(mine, cost, gradient);
    pack(mine, q, gradient);
  }
  for (int j = share.first_job; outcomes != nullptr && j < share.last_job; ++j)
    pack(mine, outcome(st, j, results[j - share.first_job]));
  std::vector<cluster::Buffer> from = cluster::allgather(mine, failed);
  for (int r = 0; r < cluster::size(); ++r) {
    const Share theirs = plan.share(r);
    for (int b = theirs.first; b < theirs.last; ++b) {
      all.cost.push_back(unpack<AggregationPart<Jet>>(from[r], gradient));
      all.summary.push_back(unpack<BlockSummary>(from[r], gradient));
    }
    for (int j = theirs.first_job; outcomes != nullptr && j < theirs.last_job; ++j)
      outcomes->push_back(unpack<JobOutcome>(from[r]));
    SLTUNE_DEMAND(from[r].done());
  }
  return all;
}

/// mean_std's second round: the spread of each block about its group's mean, block by block.
void add_spreads(const EvaluatorState& st, const Plan& plan, const Share& share,
                 const std::vector<JobResult>& results, bool gradient, Blocks& blocks) {
  const int np = st.in.size();
  std::vector<Jet> mu;
  for (int g = 0; g < st.groups(); ++g)
    mu.push_back(mean_over(blocks.cost_of(g), &AggregationPart<Jet>::sum,
                           static_cast<size_t>(st.cost_jobs[g])));
  cluster::Buffer mine;
  for (int b = share.first; b < share.last; ++b) {
    const int g = plan.block_job[b] / np;
    for (int j = plan.block_job[b]; j < plan.block_job[b + 1]; ++j)
      if (st.in_cost(j)) add_spread(blocks.cost[b], results[j - share.first_job].cost, mu[g]);
    if (cluster::distributed()) pack(mine, blocks.cost[b].spread, gradient);
  }
  if (!cluster::distributed()) return;
  int b = 0;
  for (cluster::Buffer& from : cluster::allgather(mine))
    while (!from.done()) blocks.cost[b++].spread = unpack<Jet>(from, gradient);
}

}  // namespace

std::vector<double> derivative(const Jet& x, const std::vector<int>& free) {
  std::vector<double> g(kDesignSize, 0.0);
  for (size_t q = 0; q < free.size(); ++q) g[free[q]] = x.v[static_cast<int>(q)];
  return g;
}

Blocks reduce_blocks(const EvaluatorState& st, const Plan& plan, const Share& share,
                     const std::vector<JobResult>& results, bool gradient,
                     const std::string& failed, std::vector<JobOutcome>* outcomes) {
  Blocks blocks = gather(st, plan, share, results, gradient, failed, outcomes);
  for (int b = 0; b < plan.blocks(); ++b)
    if (plan.block_job[b] % st.in.size() == 0) blocks.first_block.push_back(b);
  blocks.first_block.push_back(plan.blocks());
  if (st.spec.objective.aggregation.kind == AggKind::kMeanStd)
    add_spreads(st, plan, share, results, gradient, blocks);
  return blocks;
}

void fold_objective(const EvaluatorState& st, const Blocks& blocks, bool gradient, Evaluation& e) {
  const Objective& obj = st.spec.objective;
  Jet total(0.0);
  double weight = 0;
  for (int g = 0; g < st.groups(); ++g) {
    const double w = obj.case_weight.empty() ? 1.0 : obj.case_weight[st.places[g].c];
    const Jet a = fold(obj.aggregation, blocks.cost_of(g), static_cast<size_t>(st.cost_jobs[g]));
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
      for (int i = 0; i < st.dof(); ++i)
        for (int b = blocks.first_block[g]; b < blocks.first_block[g + 1]; ++b)
          total = std::max(total, blocks.summary[b].counted_excess[i]);
  }
  for (const BlockSummary& q : blocks.summary) e.diverged += q.diverged;
  e.objective = total.a;
  if (gradient) e.gradient = derivative(total, st.free);
}

}  // namespace sltune::eval::detail

// What an Evaluator holds beyond its interface: the rollout inputs and plans, the case scales,
// the peak limits, what set_reference learnt of the reference design and which jobs enter the
// cost; and the pieces of an evaluation (a job's result, a block's summary, the blocks of an
// evaluation on every rank) with the functions that build them. Internal to src/eval.
#pragma once

#include <atomic>
#include <limits>
#include <string>
#include <vector>

#include "plan.hpp"
#include "sltune/eval/evaluator.hpp"
#include "transport.hpp"

namespace sltune::eval::detail {

using Jet = sim::Jet8;
inline constexpr int kDesignSize = control::Design<double>::kSize;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// What set_reference learnt of the reference design (empty before it ran).
struct ReferenceRuns {
  std::vector<char> converged;      ///< per job
  std::vector<double> peak_u;       ///< per job and coordinate
  std::vector<double> cost;         ///< per job, unnormalised
  std::vector<double> worst;        ///< per group: the costliest converged scored job
  std::vector<double> settled_rms;  ///< per job (JobOutcome::settled_rms)
  bool empty() const { return cost.empty(); }
};

struct EvaluatorState {
  EvaluatorState(const sim::Problem& problem, const EvalSpec& spec, std::vector<PlantSample> plants,
                 std::vector<int> cases, int threads);

  const sim::Problem& problem() const { return in.problem; }
  const PlantSample& plant(int job) const { return in.plants[job % in.size()]; }
  int dof() const { return in.problem.dof(); }
  int modes() const { return static_cast<int>(spec.objective.modes.size()); }
  int groups() const { return static_cast<int>(places.size()); }
  int jobs() const { return groups() * in.size(); }
  /// The cost scale of job j's (problem case, mode).
  double scale_of(int job) const;
  double limit(int job, int i) const { return peak_limit[static_cast<size_t>(job) * dof() + i]; }
  /// Job j enters the cost: counted, or scored where nothing of its group is counted.
  bool in_cost(int job) const {
    return fallback[job / in.size()] ? plant(job).scored : counted[job] != 0;
  }
  /// Which jobs enter the cost: scored, and for dominance where the reference converged (all
  /// scored ones of a group where it converges nowhere).
  void count_jobs();

  RolloutInputs in;
  EvalSpec spec;
  std::vector<int> cases;     ///< indices into problem.cases
  std::vector<Place> places;  ///< per group (case of this evaluator, mode), case-major
  int threads = 1;
  int scored = 0;             ///< plants in the cost
  std::vector<double> scale;  ///< per (problem case, mode)
  std::vector<int> free{0, 1, 2, 3, 4, 5, 6};
  Plan values, gradients;
  std::vector<double> peak_limit;  ///< per job and coordinate; 0 = none
  ReferenceRuns reference;
  std::vector<char> counted;   ///< per job: scored and, for dominance, reference converged
  std::vector<char> fallback;  ///< per group: none counted, the cost takes every scored job
  std::vector<int> cost_jobs;  ///< per group: the jobs in its cost
  mutable std::atomic<long> rollouts{0};
};

/// The gradient in design coordinates of a Jet whose lane q is parameter free[q].
std::vector<double> derivative(const Jet& x, const std::vector<int>& free);

/// A job's result as Jets whose lanes are the gradient parameters (zero derivative part when
/// no gradient was asked for).
struct JobResult {
  Jet cost;
  VecX<Jet> peak_u, q_min, q_max, peak_qd;
  Jet margin_min;
  Jet sampled_margin;    ///< the sampled loop's smallest margin (+inf: not measured)
  Jet bandwidth_margin;  ///< the bandwidth's smallest margin (+inf: not measured)
  Jet settled_rms;       ///< RMS of the error vector over the settled window
  bool diverged = false;
  double t_fail = 0;
  VecX<double> ise;
};

/// What the objective, the constraints and the diagnostics need of a run of consecutive jobs of
/// one group (a block, or blocks merged): the cost's aggregation part, first largest values,
/// counts, and the times the diverged runs failed, in job order.
struct Summary {
  AggregationPart<Jet> cost;
  Jet margin{-kInf}, worst_cost{-kInf};
  Jet sampled{-kInf};    ///< the largest of minus the sampled loop's margin over the limited jobs
  Jet bandwidth{-kInf};  ///< the largest of minus the bandwidth's margin over the limited jobs
  int diverged = 0, converged_both = 0;
  std::vector<Jet> excess;          ///< per coordinate: largest peak over its limit, minus 1
  std::vector<Jet> counted_excess;  ///< the same over the counted jobs (dominance)
  std::vector<char> limited;        ///< per coordinate: some job has a limit
  std::vector<Jet> excursion;       ///< per coordinate: largest joint-limit excursion / range
  std::vector<Jet> speed;           ///< per coordinate: largest peak |q'| over its limit, - 1
  std::vector<double> peak, reference_peak;  ///< per coordinate, where both converged
  Jet settled_rms{0.0};                      ///< sum over the scored jobs where both converged ...
  double reference_rms = 0;                  ///< ... and the reference's sum over the same jobs
  std::vector<double> t_fail;
};

template <FieldsOf<AggregationPart<Jet>> S, class F>
void fields(S& s, F&& f) {
  f(s.sum), f(s.worst), f(s.spread), f(s.tail);
}
template <FieldsOf<Summary> S, class F>
void fields(S& s, F&& f) {
  f(s.cost), f(s.margin), f(s.sampled), f(s.bandwidth), f(s.worst_cost), f(s.diverged),
      f(s.converged_both), f(s.excess);
  f(s.counted_excess), f(s.limited), f(s.excursion), f(s.speed), f(s.peak), f(s.reference_peak);
  f(s.settled_rms), f(s.reference_rms), f(s.t_fail);
}
template <FieldsOf<JobOutcome> S, class F>
void fields(S& s, F&& f) {
  f(s.case_index), f(s.mode_index), f(s.plant), f(s.cost), f(s.diverged), f(s.t_fail);
  f(s.ise), f(s.peak_u), f(s.margin_min), f(s.settled_rms);
}

/// A node of a group's fixed reduction tree: its blocks [index << level, (index + 1) << level)
/// (those that exist), merged pairwise. The tree's shape follows the group's block count alone.
template <class T>
struct Node {
  int group = 0, level = 0, index = 0;
  T value;
};
template <class T, class F>
void fields(const Node<T>& s, F&& f) {
  f(s.group), f(s.level), f(s.index), f(s.value);
}
template <class T, class F>
void fields(Node<T>& s, F&& f) {
  f(s.group), f(s.level), f(s.index), f(s.value);
}

/// An evaluation reduced as this rank's rollouts come in: each block is summarised at once and
/// merged into its group's tree (a node with its sibling as soon as both are there), so the
/// results of a chunk can be dropped and a rank holds at most ~log2(blocks) nodes per group;
/// at the end every rank's nodes go round and every rank completes the trees in the same shape.
/// Sums therefore follow one pairwise order for any rank or thread count, and largest values
/// are the first largest in job order.
class Reduction {
 public:
  /// With `outcomes`, every job's outcome is appended to it, in job order, by finish.
  Reduction(const EvaluatorState& st, const Plan& plan, const Share& share, bool gradient,
            std::vector<JobOutcome>* outcomes);
  /// The results of blocks [chunk.first, chunk.last) of the share, indexed from chunk.first_job,
  /// and the seconds each of their items took (indexed from the chunk's first item).
  void add(const Share& chunk, const std::vector<JobResult>& results,
           const std::vector<double>& seconds);
  /// Every group's summary on every rank, with mean_std its second round; over MPI the plan
  /// balanced by the time every block took. Throws RankFailure on every rank when a rank
  /// reports `failed`.
  std::vector<Summary> finish(const std::string& failed);

 private:
  const EvaluatorState& st;
  const Plan& plan;
  Share share;
  bool gradient;
  std::vector<JobOutcome>* outcomes;
  std::vector<JobOutcome> mine;  ///< this rank's outcomes (over MPI)
  std::vector<Node<Summary>> nodes;
  std::vector<Jet> costs;       ///< mean_std: this rank's job costs, for the second round
  std::vector<double> seconds;  ///< per block of the share: the time its items took
};

/// The objective from the groups' summaries: per group the aggregation, then the (case, mode)
/// costs combined; fills case_mode_cost, terms, objective and (with `gradient`) their gradients.
void fold_objective(const EvaluatorState& st, const std::vector<Summary>& groups, bool gradient,
                    Evaluation& e);

/// The constraints (each g <= 0 when met, O(1)) and the peak ratios of an evaluation of
/// `designs` (per problem case, seeded as in the evaluation).
void add_constraints(const EvaluatorState& st, const std::vector<Summary>& groups,
                     const std::vector<control::Design<Jet>>& designs, Evaluation& e);

}  // namespace sltune::eval::detail

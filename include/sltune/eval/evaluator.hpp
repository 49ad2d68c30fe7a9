// The Evaluator scores SL designs: it runs every (case, mode, plant) rollout of a set on the fast
// path (plants of a (case, mode) in SIMD batches formed by job index; one plant at a time with
// Jets for gradients), in parallel (OpenMP; each job writes its own slot, no locks, no allocation
// in the time loops), and reduces them in fixed blocks of plants, block by block in index order,
// so the result is bitwise the same for any thread count and, over MPI ranks (cluster.hpp), for
// any rank count: each rank runs whole blocks and only the blocks' partial results go round.
#pragma once

#include <atomic>
#include <string>
#include <utility>
#include <vector>

#include "sltune/control/sl_controller.hpp"
#include "sltune/eval/objective.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::eval {

/// Relative peak limits stand this far inside their budget (f x the reference's peak): an
/// optimiser's constraint counts as met up to a tolerance of 1e-6, and a met limit must keep
/// the peak within the budget.
inline constexpr double kPeakLimitInset = 2e-6;

/// Constraints of a tuning problem, each as a value g(x) <= 0 when met.
struct Constraints {
  double condition21_margin = 0;       ///< (21) margin at (k1_0, k2_0) must be >= this
  bool condition21_along_run = false;  ///< also the margin's minimum along every training run
  std::vector<double> peak_u;          ///< per coordinate; 0 = no limit
  /// > 0: per case, mode and coordinate, limit = this x the largest peak |u| of the problem's
  /// own gains over the plants (their converged runs) ...
  double peak_u_relative = 0;
  /// ... or, when set, on each plant: this x the peak of the own gains on the same plant.
  bool peak_u_per_plant = false;
  bool no_divergence = true;           ///< no training rollout may diverge
  /// > 0: the peak ratio allowed on the held-out plants (uncertainty.holdout: the largest peak
  /// over them against the reference's largest, as compare judges a set), >= peak_u_relative:
  /// the budget plus the excess accepted on plants the optimiser never saw; 0: the budget.
  double peak_u_unseen = 0;
  /// > 0: per (case, mode), the costliest scored plant may cost at most this x the reference's
  /// costliest (over the plants where the reference converges): no worse in the tail.
  double worst_cost_relative = 0;
};

/// Everything beyond the simulation that defines how designs are scored.
struct EvalSpec {
  Objective objective;
  Constraints constraints;
  Uncertainty uncertainty;
};

/// One rollout's outcome, as values. Plants with `scored == false` enter no cost and no
/// peak limit, only the no-divergence constraint.
struct JobOutcome {
  int case_index = 0, mode_index = 0, plant = 0;
  double cost = 0;
  bool diverged = false;
  double t_fail = 0;
  VecX<double> ise, peak_u;
  double margin_min = 0;
};

struct Evaluation {
  double objective = 0;
  std::vector<double> gradient;  ///< d objective / d design[k], k = 0..6 (empty without)
  std::vector<std::string> constraint_names;
  std::vector<double> constraints;           ///< <= 0 when met
  std::vector<std::vector<double>> constraint_gradients;  ///< per constraint, 7 entries
  std::vector<double> case_mode_cost;        ///< aggregated cost per (case, mode), case-major
  /// With combine: worst, the weighted (case, mode) costs whose largest is the objective (so an
  /// optimiser can minimise it as t subject to term <= t: the epigraph form); with `gradient`
  /// their derivatives, 7 entries each.
  std::vector<double> terms;
  std::vector<std::vector<double>> term_gradients;
  std::vector<JobOutcome> jobs;              ///< (case, mode, plant), case-major; with outcomes
  int diverged = 0;
  /// Once the evaluator has a reference: Evaluator::peak_ratios of this evaluation.
  std::vector<double> peak_ratio;

  bool feasible(double tol = 0) const;
};

class Evaluator {
 public:
  /// Scores designs over `cases` (indices into problem.cases; empty = all) on `plants`.
  /// `threads` <= 0 uses OpenMP's default.
  Evaluator(const sim::Problem& problem, const EvalSpec& spec, std::vector<PlantSample> plants,
            std::vector<int> cases = {}, int threads = 0);
  /// The Evaluator keeps a reference to the problem: a temporary would dangle.
  Evaluator(sim::Problem&&, const EvalSpec&, std::vector<PlantSample>, std::vector<int> = {},
            int = 0) = delete;

  /// One design for every case; with `gradient`, exact derivatives by ceres::Jet (in the
  /// parameters of set_gradient_parameters; the others' entries are 0). Without `outcomes`,
  /// Evaluation::jobs stays empty (over MPI: no per-rollout result leaves its rank).
  Evaluation evaluate(const control::Design<double>& design, bool gradient = false,
                      bool outcomes = true) const;
  /// A design per case of the problem (indexed like problem.cases); values only.
  Evaluation evaluate_per_case(const std::vector<control::Design<double>>& designs) const;

  /// Least-squares form of `evaluate` for a `mean` aggregation: per rollout, coordinate and
  /// window of the run (kWindows of them) the square root of the weighted integral of e_i^2 and
  /// of u_i^2 over it, so that 1/2 sum r^2 = objective while every rollout converges, no peak
  /// limit is exceeded and no converged cost reaches the penalty cap. On top of that: a hinge
  /// max(0, peak|u|/limit - 1) per limited coordinate (a soft limit), and a diverged rollout,
  /// scored or stability-only, contributes its penalty as one flat residual. With `jacobian`
  /// (num_residuals() x gradient parameters, row-major), exact derivatives by ceres::Jet.
  void residuals(const control::Design<double>& design, double* r, double* jacobian) const;
  int num_residuals() const;
  static constexpr int kWindows = 16;
  /// Plants per block of the reduction: the sums over a (case, mode) are taken block by block,
  /// and a rank runs whole blocks.
  static constexpr int kBlockPlants = 1024;

  /// The design parameters (indices into Design) gradients are taken in: all by default. Fewer
  /// make gradients cheaper (a Jet with 4 lanes instead of 8 for up to 4).
  void set_gradient_parameters(std::vector<int> free);
  const std::vector<int>& gradient_parameters() const { return free_; }

  /// Scores `reference` (one design per problem case, e.g. the problem's own gains) and derives
  /// from it the relative peak-|u| limits and, with normalise_by_reference, the case scales.
  void set_reference(const std::vector<control::Design<double>>& reference);

  const std::vector<PlantSample>& plants() const { return plants_; }
  const std::vector<int>& cases() const { return cases_; }
  int jobs() const;
  int threads() const { return threads_; }
  /// Rollouts run so far by evaluate, evaluate_per_case, residuals and set_reference.
  long rollouts() const { return rollouts_.load(); }
  /// Peak-|u| limit of job `job` (as in Evaluation::jobs) on coordinate i; 0 = none.
  double peak_limit(int job, int i) const { return peak_limit_[job * problem_.dof() + i]; }
  /// Per (case, mode, coordinate), case-major: the largest peak |u| of `e` over the scored plants
  /// where it and the reference both converge, over the reference's largest there (as compare
  /// judges a set); NaN where there is no such plant. Needs an evaluation made after
  /// set_reference.
  std::vector<double> peak_ratios(const Evaluation& e) const;
  /// Multiplies the peak limits of every plant of (case, mode, coordinate) k by factor[k].
  void scale_peak_limits(const std::vector<double>& factor);

 private:
  /// Work for one thread: jobs order[first, first + count) of one (case, mode); with `jet`, one
  /// scored job with derivatives, else a batch of values.
  struct Item {
    int first = 0, count = 0;
    bool jet = false;
  };
  /// Items in blocks: block b holds jobs [block_job[b], block_job[b + 1]) of one (case, mode), run
  /// by items [block_item[b], block_item[b + 1]).
  struct Plan {
    std::vector<int> order;
    std::vector<Item> items;
    std::vector<int> block_job{0}, block_item{0};
    int blocks() const { return static_cast<int>(block_job.size()) - 1; }
  };
  Plan plan(bool gradient) const;
  /// The blocks [first, second) of `pl` rank `rank` runs (no structured binding of it where
  /// OpenMP or a lambda would capture it: clang 14 refuses).
  static std::pair<int, int> blocks_of(const Plan& pl, int rank);
  /// Rank 0's `designs` on every rank; what makes this rank's evaluation fail, or "".
  static std::string share(std::vector<control::Design<double>>& designs);
  Evaluation run(std::vector<control::Design<double>> designs, bool gradient, bool outcomes) const;
  /// Which jobs enter the cost: scored, and for dominance where the reference converged (all
  /// scored ones of a (case, mode) where it converges nowhere).
  void count_jobs();
  const sim::Scenario& scenario(int c, int plant) const;
  int residuals_per_job() const;
  int window() const;
  /// Runs every item of `plan` in parallel: jet(job, truth, nominal, scenario, grid, settings,
  /// case) or batch(jobs, count, truths, scenarios, nominal, grid, settings, case).
  template <class JetFn, class BatchFn>
  void for_items(const Plan& plan, int first, int last, JetFn&& jet, BatchFn&& batch) const;

  const sim::Problem& problem_;
  EvalSpec spec_;
  std::vector<PlantSample> plants_;
  std::vector<int> cases_;
  int threads_;
  int scored_ = 0;                               ///< plants in the cost
  std::vector<double> scale_;                    ///< per (problem case, mode)
  std::vector<std::vector<sim::Scenario>> scaled_;  ///< [case][plant] when disturbance varies
  std::vector<sim::CaseGrid> grids_;                ///< per problem case
  std::vector<int> free_{0, 1, 2, 3, 4, 5, 6};
  Plan values_, gradients_;
  mutable std::atomic<long> rollouts_{0};
  std::vector<double> peak_limit_;  ///< per job and coordinate
  std::vector<char> reference_converged_;  ///< per job, once set_reference ran
  std::vector<double> reference_peak_u_;   ///< per job and coordinate, once set_reference ran
  std::vector<double> reference_cost_;     ///< per job, once set_reference ran
  std::vector<double> reference_worst_;    ///< per (case, mode): the costliest converged job
  std::vector<char> counted_;              ///< per job: scored and, for dominance, reference converged
  std::vector<char> fallback_;             ///< per (case, mode): none counted, the cost takes every scored job
  std::vector<int> cost_jobs_;             ///< per (case, mode): the jobs in its cost
};

}  // namespace sltune::eval

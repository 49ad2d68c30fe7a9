// The Evaluator scores SL designs: it runs every (case, mode, plant) rollout of a set on the fast
// path (plants of a (case, mode) in SIMD batches formed by job index; one plant at a time with
// Jets for gradients), in parallel (OpenMP; each job writes its own result, no locks, no
// allocation in the time loops), and reduces them in fixed blocks of plants merged in a fixed
// pairwise tree, so the result is bitwise the same for any thread count and, over MPI ranks
// (cluster.hpp), for any rank count: each rank runs whole blocks, reduces them as they come and
// only its partial trees go round. The plan, the reduction and the constraints live in src/eval
// (plan.hpp, evaluator_state.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "sltune/control/sl_controller.hpp"
#include "sltune/eval/constraints.hpp"
#include "sltune/eval/objective.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::eval {

/// Everything beyond the simulation that defines how designs are scored.
struct EvalSpec {
  Objective objective;
  Constraints constraints;
  Uncertainty uncertainty;
};

/// One rollout's outcome, as values. Plants with `scored == false` enter no cost; without
/// `limited` no peak limit either, only the no-divergence constraint.
struct JobOutcome {
  int case_index = 0, mode_index = 0, plant = 0;
  double cost = 0;
  bool diverged = false;
  double t_fail = 0;
  VecX<double> ise, peak_u;
  double margin_min = 0;
  double settled_rms = 0;  ///< RMS of the error vector (every coordinate) over the settled window
};

struct Evaluation {
  double objective = 0;
  std::vector<double> gradient;  ///< d objective / d design[k], k = 0..6 (empty without)
  std::vector<std::string> constraint_names;
  std::vector<double> constraints;                        ///< <= 0 when met
  std::vector<std::vector<double>> constraint_gradients;  ///< per constraint, 7 entries
  std::vector<double> case_mode_cost;  ///< aggregated cost per (case, mode), case-major
  /// With combine: worst, the weighted (case, mode) costs whose largest is the objective (so an
  /// optimiser can minimise it as t subject to term <= t: the epigraph form); with `gradient`
  /// their derivatives, 7 entries each.
  std::vector<double> terms;
  std::vector<std::vector<double>> term_gradients;
  std::vector<JobOutcome> jobs;  ///< (case, mode, plant), case-major; with outcomes
  int diverged = 0;
  /// Once the evaluator has a reference: Evaluator::peak_ratios of this evaluation.
  std::vector<double> peak_ratio;

  bool feasible(double tol = 0) const;
};

namespace detail {
struct EvaluatorState;
}

/// What an Evaluator of `plants` plants of `problem` holds at most, in bytes, for every case in
/// both modes: the plants, per rollout the peak limits, the reference's values and the plans,
/// and while set_reference (or an evaluation asked for its outcomes) runs, every rollout's
/// outcome. Results are reduced as they come and do not count: an evaluation's memory grows
/// with the plants, not with their rollouts' results. The loader checks sample sets against it.
double evaluation_bytes(const sim::Problem& problem, long plants);

class Evaluator {
 public:
  /// Scores designs over `cases` (indices into problem.cases; empty = all) on `plants`.
  /// `threads` <= 0 uses OpenMP's default. Throws ArgumentError without plants, without a
  /// scored plant, without modes or for a case index out of range.
  Evaluator(const sim::Problem& problem, const EvalSpec& spec, std::vector<PlantSample> plants,
            std::vector<int> cases = {}, int threads = 0);
  /// The Evaluator keeps a reference to the problem: a temporary would dangle.
  Evaluator(sim::Problem&&, const EvalSpec&, std::vector<PlantSample>, std::vector<int> = {},
            int = 0) = delete;
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  /// One design for every case; with `gradient`, exact derivatives by ceres::Jet (in the
  /// parameters of set_gradient_parameters; the others' entries are 0). Without `outcomes`,
  /// Evaluation::jobs stays empty (over MPI: no per-rollout result leaves its rank).
  Evaluation evaluate(const control::Design<double>& design, bool gradient = false,
                      bool outcomes = true) const;
  /// A design per case of the problem (indexed like problem.cases); values only. Throws
  /// ArgumentError for another number of designs.
  Evaluation evaluate_per_case(const std::vector<control::Design<double>>& designs) const;

  /// Least-squares form of `evaluate` for a `mean` aggregation: per rollout, coordinate and
  /// window of the run (kWindows of them) the square root of the weighted integral of e_i^2 and
  /// of u_i^2 over it, so that 1/2 sum r^2 = objective while every rollout converges, no peak
  /// limit is exceeded and no converged cost reaches the penalty cap. On top of that: a hinge
  /// max(0, peak|u|/limit - 1) per limited coordinate (a soft limit), with joint limits one on
  /// each coordinate's excursion past them over the joint's range, and a diverged rollout,
  /// scored or stability-only, contributes its penalty as one flat residual. With `jacobian`
  /// (num_residuals() x gradient parameters, row-major), exact derivatives by ceres::Jet.
  void residuals(const control::Design<double>& design, double* r, double* jacobian) const;
  int num_residuals() const;
  static constexpr int kWindows = 16;
  /// Plants per block of the reduction, one logical batch (one AVX-512 register of plants, two
  /// AVX2 ones): a (case, mode)'s sums are taken block by block and the blocks merged pairwise in
  /// a fixed tree, and a rank runs whole blocks.
  static constexpr int kBlockPlants = 8;

  /// The design parameters (indices into Design) gradients are taken in: all by default. Fewer
  /// make gradients cheaper (a Jet with 4 lanes instead of 8 for up to 4). Throws
  /// ArgumentError for none, more than Design::kSize or an index out of range.
  void set_gradient_parameters(std::vector<int> free);
  const std::vector<int>& gradient_parameters() const;

  /// Scores `reference` (one design per problem case, e.g. the problem's own gains) and derives
  /// from it the relative peak-|u| limits and, with normalise_by_reference, the case scales.
  /// Throws ArgumentError for another number of designs.
  void set_reference(const std::vector<control::Design<double>>& reference);

  const std::vector<PlantSample>& plants() const;
  const std::vector<int>& cases() const;
  int jobs() const;
  int threads() const;
  /// Rollouts run so far by evaluate, evaluate_per_case, residuals and set_reference.
  long rollouts() const;
  /// The RK4 steps per sample of problem case c in `mode` on this set (sim::SimSettings::
  /// substeps; with `auto`, the most any of its plants needs).
  int substeps(int c, sim::Mode mode) const;
  /// Peak-|u| limit of job `job` (as in Evaluation::jobs) on coordinate i; 0 = none.
  double peak_limit(int job, int i) const;
  /// Per (case, mode, coordinate), case-major: the largest peak |u| of `e` over the limited plants
  /// where it and the reference both converge, over the reference's largest there (as compare
  /// judges a set); NaN where there is no such plant. Throws ArgumentError before
  /// set_reference or for an evaluation made before it.
  std::vector<double> peak_ratios(const Evaluation& e) const;
  /// Multiplies the peak limits of every plant of (case, mode, coordinate) k by factor[k].
  /// Throws ArgumentError unless there is one factor per (case, mode, coordinate).
  void scale_peak_limits(const std::vector<double>& factor);

 private:
  Evaluation run(std::vector<control::Design<double>> designs, bool gradient, bool outcomes) const;

  std::unique_ptr<detail::EvaluatorState> state_;
};

}  // namespace sltune::eval

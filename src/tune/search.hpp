// Internal: one search of the design space, a run of the pipeline from one start point, as the
// NLopt and Ceres back-ends share it: cached evaluations, the best point (feasible first), the
// history and progress reporting.
#pragma once

#include <chrono>
#include <exception>
#include <string>
#include <vector>

#include "sltune/tune/tuner.hpp"

namespace sltune::tune::detail {

constexpr double kFeasTol = kFeasibilityTolerance;

/// The largest constraint value of `e` (<= 0 when every constraint is met).
double violation(const eval::Evaluation& e);

class Search {
 public:
  Search(const eval::Evaluator& evaluator, const DesignSpace& space, const TuneOptions& options,
         const ProgressFn& progress, const std::atomic<bool>* stop, int* evals_total, int budget,
         std::chrono::steady_clock::time_point t0, EvaluationLog* log = nullptr);

  /// Evaluation at x (free parameters, x space), cached for the last point.
  const eval::Evaluation& evaluate(const double* x, bool gradient);
  /// Chain rule to x space: g[j] = dg/ddesign[free[j]] * ddesign/dx[j].
  void to_x_gradient(const std::vector<double>& dg, const double* x, double* out) const;
  bool stopped() const { return (stop_ != nullptr && stop_->load()) || log_failure != nullptr; }
  /// A stage's run begins: the stall rule (TuneOptions::stall_evals) counts from here, for a
  /// local stage only (a global one's budget is its sampling).
  void begin_stage(bool local);
  /// The stall rule holds: the best feasible objective has fallen by no more than stall_rel
  /// (relative) over the stage's last stall_evals evaluations.
  bool stalled() const;
  /// At the end of a search: the best point's evaluation in full (those the optimisers ask for
  /// hold no per-rollout outcomes, replayed ones neither constraint names nor peak ratios).
  void complete_best();

  const eval::Evaluator& evaluator;
  const DesignSpace& space;
  const TuneOptions& options;
  double condition21_margin = 0;  ///< required (21) margin at (k1_0, k2_0)
  std::uint64_t seed = 1;         ///< of this search's stochastic stages (per restart)
  double objective_scale = 1;     ///< the objective as an optimiser sees it: times this
  int stage = 0;                  ///< index into options.stages
  std::string stage_name;
  /// The number of searched (free) parameters.
  int n() const { return static_cast<int>(space.free().size()); }

  std::vector<double> best_x;
  double best_value = 0, best_violation = 0;
  bool best_feasible = false, has_best = false;
  eval::Evaluation best_eval;
  std::vector<HistoryPoint> history;
  /// Why the log could not be replayed (thrown by the tuner once the optimiser has returned:
  /// NLopt turns exceptions from its callbacks into a plain failure).
  std::exception_ptr log_failure;

 private:
  const ProgressFn& progress_;
  const std::atomic<bool>* stop_;
  int* evals_total_;
  int budget_;
  std::chrono::steady_clock::time_point t0_;
  std::vector<double> cached_x_;
  bool cached_grad_ = false;
  eval::Evaluation cached_;
  EvaluationLog* log_;
  bool best_gradient_ = false;  ///< the best point was evaluated with gradients (same values again)
  bool stall_rule_ = false;       ///< the stage is local and the rule is on
  std::vector<double> stage_best_;  ///< the best feasible objective after each of the stage's evaluations
};

}  // namespace sltune::tune::detail

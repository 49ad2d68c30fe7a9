// Internal: the state of one design's optimisation shared by the NLopt and Ceres back-ends:
// cached evaluations, the best point (feasible first), the history and progress reporting.
#pragma once

#include <chrono>
#include <exception>
#include <string>
#include <vector>

#include "sltune/tune/tuner.hpp"

namespace sltune::tune::detail {

constexpr double kFeasTol = kFeasibilityTolerance;

class Run {
 public:
  Run(const eval::Evaluator& ev, const DesignSpace& space, const TuneOptions& opt,
      const ProgressFn& progress, const std::atomic<bool>* stop, int* evals_total, int budget,
      std::chrono::steady_clock::time_point t0, EvaluationLog* log = nullptr);

  /// Evaluation at x (free parameters, x space), cached for the last point.
  const eval::Evaluation& evaluate(const double* x, bool gradient);
  /// Chain rule to x space: g[j] = dg/ddesign[free[j]] * ddesign/dx[j].
  void to_x_gradient(const std::vector<double>& dg, const double* x, double* out) const;
  bool stopped() const { return (stop_ != nullptr && stop_->load()) || log_failure != nullptr; }
  /// At the end of a run: the best point's evaluation in full (those the optimisers ask for hold
  /// no per-rollout outcomes, replayed ones neither constraint names nor peak ratios).
  void complete_best();

  const eval::Evaluator& ev;
  const DesignSpace& space;
  const TuneOptions& opt;
  double condition21_margin = 0;  ///< required (21) margin at (k1_0, k2_0)
  std::uint64_t seed = 1;         ///< of this run's stochastic stages (per restart)
  double objective_scale = 1;     ///< the objective as an optimiser sees it: times this
  int stage = 0;
  std::string stage_name;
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
};

/// One local or global optimisation from x0 with at most `max_evals` evaluations; returns how
/// it ended.
std::string run_nlopt(Run& run, const std::string& algorithm, const std::vector<double>& x0,
                      int max_evals);
std::string run_ceres(Run& run, const std::vector<double>& x0, int max_iterations);

}  // namespace sltune::tune::detail

// How a set of rollouts becomes one number: the cost of a rollout (weighted ISE plus control
// effort, normalised per case), a finite penalty for a diverged rollout, aggregation over the
// plants of a set (mean, worst, CVaR, mean + k std) and a weighted sum over cases and modes.
#pragma once

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "sltune/scalar.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::eval {

enum class AggKind { kMean, kWorst, kCvar, kMeanStd };

struct Aggregation {
  AggKind kind = AggKind::kMean;
  double param = 0;  ///< beta for cvar (0 <= beta < 1), kappa for mean_std (>= 0)

  std::string text() const;
  /// Only `mean` is a sum of squares (what Ceres can minimise).
  bool is_sum_of_squares() const { return kind == AggKind::kMean; }
};

struct Objective {
  std::vector<double> error_weight;   ///< per coordinate, on integral of e_i^2
  std::vector<double> effort_weight;  ///< per coordinate, on integral of u_i^2
  std::vector<double> case_weight;    ///< per case
  std::vector<sim::Mode> modes{sim::Mode::kContinuous};
  Aggregation aggregation;
  double divergence_penalty = 10;  ///< cost of a run diverging at t = T; 2x that at t = 0
  /// false: divide a case's cost by case_scale (a robot that never moves costs 1);
  /// true ("problem_gains"): by the mean cost of the problem's own gains on the same plants
  /// (per case and mode, over their converged runs), so that 1 means "as good as the reference
  /// gains" in that case and mode.
  bool normalise_by_reference = false;
  /// How the (case, mode) costs combine: false = weighted mean; true = the worst weighted cost
  /// (minimax: with normalise_by_reference, "improve every case over the reference").
  bool worst_case = false;
  /// With worst_case ("dominance"): the objective is max(worst cost - 1, largest peak/limit - 1),
  /// both over the plants where the reference gains converge (as `compare` judges), so it is
  /// negative exactly when the design beats the reference cost in every (case, mode) and keeps
  /// every peak below its limit there. The peak limits are then part of the score, not
  /// constraints; divergence anywhere is left to the no-divergence constraint.
  bool dominance = false;
};

/// The cost scale of a case: sum_i w_i * integral of (r_i(t) - q0_i)^2 dt, the weighted ISE of
/// a robot that never moves. Dividing by it makes costs of different cases comparable.
double case_scale(const sim::Problem& problem, const sim::Scenario& scenario,
                  const std::vector<double>& error_weight);

/// Cost of one rollout: (sum w_i ISE_i + sum rho_i int u_i^2) / scale, capped at the penalty, or
/// for a diverged run penalty * (2 - t_fail / T): finite, above every converged cost, and larger
/// the earlier the run failed.
template <typename T>
T rollout_cost(const sim::RolloutResult<T>& r, const Objective& obj, double scale,
               double horizon) {
  if (r.diverged) return T(obj.divergence_penalty * (2.0 - r.t_fail / horizon));
  T c(0);
  for (size_t i = 0; i < obj.error_weight.size(); ++i)
    c += obj.error_weight[i] * r.whole.ise(i) + obj.effort_weight[i] * r.effort(i);
  c /= scale;
  return value_of(c) < obj.divergence_penalty ? c : T(obj.divergence_penalty);
}

/// Aggregates `v` (one value per plant of a set) in a fixed order: the same inputs give the
/// same bits whatever produced them.
template <typename T>
T aggregate(const Aggregation& a, const std::vector<T>& v) {
  using std::sqrt;
  const size_t n = v.size();
  auto mean_of = [&](auto first, auto last) {
    T s(0);
    for (auto it = first; it != last; ++it) s += v[*it];
    return s / static_cast<double>(last - first);
  };
  std::vector<size_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  switch (a.kind) {
    case AggKind::kMean:
      return mean_of(idx.begin(), idx.end());
    case AggKind::kWorst:
      return v[*std::max_element(idx.begin(), idx.end(), [&](size_t i, size_t j) {
        return value_of(v[i]) < value_of(v[j]);
      })];
    case AggKind::kCvar: {
      // Mean of the worst ceil((1 - beta) n) values (at least one).
      std::stable_sort(idx.begin(), idx.end(),
                       [&](size_t i, size_t j) { return value_of(v[i]) > value_of(v[j]); });
      const size_t m = std::clamp<size_t>(
          static_cast<size_t>(std::ceil((1.0 - a.param) * static_cast<double>(n) - 1e-9)), 1, n);
      return mean_of(idx.begin(), idx.begin() + static_cast<long>(m));
    }
    case AggKind::kMeanStd: {
      const T mu = mean_of(idx.begin(), idx.end());
      T var(0);
      for (const T& x : v) var += (x - mu) * (x - mu);
      var /= static_cast<double>(n);
      return value_of(var) > 0 ? T(mu + a.param * sqrt(var)) : mu;
    }
  }
  return T(0);
}

}  // namespace sltune::eval

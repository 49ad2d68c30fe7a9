// How a set of rollouts becomes one number: the cost of a rollout (weighted ISE plus control
// effort, normalised per case), a finite penalty for a diverged rollout and the aggregation over
// the plants of a set (mean, worst, CVaR, mean + k std), taken block by block and the blocks'
// parts merged, so that the Evaluator's reduction and a direct aggregate() follow the one rule.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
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
T rollout_cost(const sim::RolloutResult<T>& r, const Objective& obj, double scale, double horizon) {
  if (r.diverged) return T(obj.divergence_penalty * (2.0 - r.t_fail / horizon));
  T c(0);
  for (size_t i = 0; i < obj.error_weight.size(); ++i)
    c += obj.error_weight[i] * r.whole.ise(i) + obj.effort_weight[i] * r.effort(i);
  c /= scale;
  return value_of(c) < obj.divergence_penalty ? c : T(obj.divergence_penalty);
}

/// The number of the `count` values the CVaR tail at `beta` averages: ceil((1 - beta) count),
/// 1e-9 below so that a whole number computed in floating point is not rounded up, at least 1.
inline size_t cvar_tail_count(double beta, size_t count) {
  return std::clamp<size_t>(
      static_cast<size_t>(std::ceil((1.0 - beta) * static_cast<double>(count) - 1e-9)), 1, count);
}

/// `v` cut to its `m` largest values, largest first, ties in their order. Sorted by index:
/// std::stable_sort's scratch buffer ignores the 64-byte alignment of an AVX-512 Jet.
template <typename T>
void keep_largest(std::vector<T>& v, size_t m) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return value_of(v[x]) > value_of(v[y]); });
  std::vector<T> kept;
  for (size_t k = 0; k < std::min(m, order.size()); ++k) kept.push_back(v[order[k]]);
  v = std::move(kept);
}

/// What an aggregation needs of a run of consecutive values of a set (a block): their sum, the
/// first largest, for cvar the largest ones (largest first, ties in order) and for mean_std, in
/// a second round once the set's mean is known, the sum of squared deviations from it. The
/// parts of consecutive blocks fold, in block order, to the aggregation of the whole set.
template <typename T>
struct AggregationPart {
  T sum{0.0}, worst{-std::numeric_limits<double>::infinity()}, spread{0.0};
  std::vector<T> tail;
};

/// Adds the next value of the block (first round).
template <typename T>
void add_value(const Aggregation& a, AggregationPart<T>& part, const T& x) {
  part.sum += x;
  if (value_of(x) > value_of(part.worst)) part.worst = x;
  if (a.kind == AggKind::kCvar) part.tail.push_back(x);
}

/// Ends a block's first round: its tail cut to what the tail of the whole set (`count` values)
/// can hold.
template <typename T>
void close_block(const Aggregation& a, AggregationPart<T>& part, size_t count) {
  if (a.kind == AggKind::kCvar) keep_largest(part.tail, cvar_tail_count(a.param, count));
}

/// Adds the next value of the block in the second round (mean_std), `mu` the set's mean.
template <typename T>
void add_spread(AggregationPart<T>& part, const T& x, const T& mu) {
  part.spread += (x - mu) * (x - mu);
}

/// Merges `next`, the part of the values right after those of `into`, into `into`: the part of
/// both runs together, as a set of `count` values keeps it. Associative but for the rounding of
/// the sums (a later largest value replaces an earlier only when strictly larger; the tail keeps
/// the largest, ties in order), so the Evaluator's tree of blocks folds to the set's aggregation,
/// its sums in the tree's one order.
template <typename T>
void merge(const Aggregation& a, AggregationPart<T>& into, const AggregationPart<T>& next,
           size_t count) {
  into.sum += next.sum;
  into.spread += next.spread;
  if (value_of(next.worst) > value_of(into.worst)) into.worst = next.worst;
  if (next.tail.empty()) return;
  into.tail.insert(into.tail.end(), next.tail.begin(), next.tail.end());
  close_block(a, into, count);
}

/// The sum of `field` over the parts, in order, over `count`.
template <typename T>
T mean_over(std::span<const AggregationPart<T>> parts, T AggregationPart<T>::*field, size_t count) {
  T s = parts[0].*field;
  for (size_t b = 1; b < parts.size(); ++b) s += parts[b].*field;
  return s / static_cast<double>(count);
}

/// The aggregation of a set of `count` values from the parts of its blocks, in block order.
template <typename T>
T fold(const Aggregation& a, std::span<const AggregationPart<T>> parts, size_t count) {
  using std::sqrt;
  switch (a.kind) {
    case AggKind::kMean:
      return mean_over(parts, &AggregationPart<T>::sum, count);
    case AggKind::kWorst: {
      T w = parts[0].worst;
      for (size_t b = 1; b < parts.size(); ++b)
        if (value_of(parts[b].worst) > value_of(w)) w = parts[b].worst;
      return w;
    }
    case AggKind::kCvar: {
      std::vector<T> tail;
      for (const AggregationPart<T>& p : parts)
        tail.insert(tail.end(), p.tail.begin(), p.tail.end());
      const size_t m = cvar_tail_count(a.param, count);
      keep_largest(tail, m);
      T s(0.0);
      for (const T& x : tail) s += x;
      return s / static_cast<double>(m);
    }
    case AggKind::kMeanStd: {
      const T mu = mean_over(parts, &AggregationPart<T>::sum, count);
      const T var = mean_over(parts, &AggregationPart<T>::spread, count);
      return value_of(var) > 0 ? T(mu + a.param * sqrt(var)) : mu;
    }
  }
  return T(0.0);
}

/// Aggregates `v` (one value per plant of a set, at least one) as one block: the same inputs
/// give the same bits whatever produced them.
template <typename T>
T aggregate(const Aggregation& a, const std::vector<T>& v) {
  AggregationPart<T> part;
  for (const T& x : v) add_value(a, part, x);
  close_block(a, part, v.size());
  const std::span<const AggregationPart<T>> parts(&part, 1);
  if (a.kind == AggKind::kMeanStd) {
    const T mu = mean_over(parts, &AggregationPart<T>::sum, v.size());
    for (const T& x : v) add_spread(part, x, mu);
  }
  return fold(a, parts, v.size());
}

}  // namespace sltune::eval

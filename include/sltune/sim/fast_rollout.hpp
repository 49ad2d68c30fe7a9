// The fast rollout, the one the evaluator, compare and the tuner use: the reference of a case on
// its time grid computed once and shared by every plant, sin/cos of q once per RK4 stage for
// the controller and the plant, and a batch of plants advanced together in SIMD lanes (one
// plant per lane, each diverging on its own). It computes what sim::rollout computes.
#pragma once

#include <vector>

#include "sltune/sim/rollout.hpp"

namespace sltune::sim {

using Jet4 = ceres::Jet<double, 4>;

/// r, r' and r'' of every coordinate on the RK4 time grid of a case run with `substeps` RK4
/// steps of hs = h / substeps per sample: index 2m is the start of step m = k substeps + j,
/// t_k + j hs, and 2m + 1 its midpoint (2 steps substeps + 1 points; the sample t_k = k h is at
/// 2 k substeps), by the formulas of CoordReference::eval (sinusoids with vector sin and cos).
struct CaseGrid {
  int dof = 0;
  int substeps = 1;
  std::vector<double> t;          ///< [g]
  std::vector<double> r, rd, rdd; ///< [g * dof + i]
};
CaseGrid make_grid(const Scenario& scenario, const SimSettings& settings, int substeps = 1);
/// make_grid into `grid`, reusing its storage.
void build_grid(const Scenario& scenario, const SimSettings& settings, CaseGrid& grid,
                int substeps = 1);

/// Plants one rollout_batch advances together: the SIMD width of this build (8 with AVX-512,
/// 4 with AVX, 2 with SSE2), at most kMaxBatchWidth.
int batch_width();
inline constexpr int kMaxBatchWidth = 16;

/// Runs `lanes` (1..batch_width()) plants of one case at once: truths[l] under the disturbance
/// of scenarios[l] (they differ only in disturbance magnitudes: reference, initial state and
/// pulse timing are scenarios[0]'s, and `grid` is its grid). Writes out[0..lanes). A partly
/// filled batch runs the same code as a full one, so a plant's result does not depend on which
/// batch it is in. `pulse`: also measure pulse_peak and recovery. `windows` (optional,
/// lanes x num_windows x 2n entries, lane-major): as for rollout_fast.
template <class Plant>
void rollout_batch(const Plant* const* truths, const Scenario* const* scenarios, int lanes,
                   const Plant& nominal, const CaseGrid& grid, const SimSettings& settings,
                   const control::Design<double>& design, bool pulse, RolloutResult<double>* out,
                   double* windows = nullptr, int window = 1);

/// Windows of `window` sample intervals that cover a run (the last may be shorter).
inline int num_windows(const SimSettings& s, int window) { return (s.steps + window - 1) / window; }

/// One plant on the fast path, for T = double or a Jet (derivatives in the design's lanes).
/// `windows` (optional, num_windows * 2n entries): per window of `window` sample intervals, the
/// trapezoidal integrals of e_i^2 (n entries) and u_i^2 (n entries) over it.
template <class Plant, typename T>
RolloutResult<T> rollout_fast(const Plant& truth, const Plant& nominal, const Scenario& scenario,
                              const CaseGrid& grid, const SimSettings& settings,
                              const control::Design<T>& design, bool pulse = false,
                              T* windows = nullptr, int window = 1);

/// The explicit instantiations of rollout_batch and rollout_fast (T = double, Jet4 and Jet8)
/// for the plant model::P, with `EXTERN` empty (fast_rollout.cpp, for every plant of
/// SLTUNE_PLANTS) or `extern` (here).
#define SLTUNE_FAST_TEMPLATES(P, EXTERN)                                                           \
  EXTERN template void rollout_batch<model::P>(const model::P* const*, const Scenario* const*,     \
                                               int, const model::P&, const CaseGrid&,              \
                                               const SimSettings&, const control::Design<double>&, \
                                               bool, RolloutResult<double>*, double*, int);        \
  SLTUNE_FAST_TEMPLATE(P, double, EXTERN)                                                          \
  SLTUNE_FAST_TEMPLATE(P, Jet4, EXTERN)                                                            \
  SLTUNE_FAST_TEMPLATE(P, Jet8, EXTERN)
#define SLTUNE_FAST_TEMPLATE(P, T, EXTERN)                                                    \
  EXTERN template RolloutResult<T> rollout_fast<model::P, T>(                                 \
      const model::P&, const model::P&, const Scenario&, const CaseGrid&, const SimSettings&, \
      const control::Design<T>&, bool, T*, int);
#define SLTUNE_FAST_EXTERN(P) SLTUNE_FAST_TEMPLATES(P, extern)
SLTUNE_PLANTS(SLTUNE_FAST_EXTERN)
#undef SLTUNE_FAST_EXTERN

}  // namespace sltune::sim

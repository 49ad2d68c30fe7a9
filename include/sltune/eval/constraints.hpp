// The constraints of a tuning problem (each a value g(x) <= 0 when met in training) and what
// the verdict, the tune's held-out check and verify derive from them, resolved in one place.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace sltune::eval {

/// Relative peak limits stand this far inside their budget (f x the reference's peak): an
/// optimiser's constraint counts as met up to a tolerance of 1e-6, and a met limit must keep
/// the peak within the budget.
inline constexpr double kPeakLimitInset = 2e-6;

/// The default gain margin of the sampled loop (Constraints::sampled_gain_margin): 6 dB, the
/// classical margin for a loop whose plant gain is known only to a factor of two.
inline constexpr double kSampledGainMargin = 2.0;

/// Constraints of a tuning problem, each as a value g(x) <= 0 when met.
struct Constraints {
  double condition21_margin = 0;       ///< (21) margin at (k1_0, k2_0) must be >= this
  bool condition21_along_run = false;  ///< also the margin's minimum along every training run
  /// >= 1: in the sampled reading, the per-sample loop at the learned gains (k1(t), k2(t)) stays
  /// stable at every sample of every limited training run with all its loop gains multiplied
  /// by this (a gain margin; control::sampled_loop); 0: not constrained.
  double sampled_gain_margin = kSampledGainMargin;
  std::vector<double> peak_u;  ///< per coordinate; 0 = no limit
  /// The actuators' own limits, per coordinate, that a verdict checks on unseen plants when
  /// peak_u holds the training plants to a fraction of them (empty: peak_u itself).
  std::vector<double> peak_u_limit;
  /// > 0: per case, mode and coordinate, limit = this x the largest peak |u| of the problem's
  /// own gains over the plants (their converged runs) ... 0 (the default): no relative peak
  /// condition anywhere (training, verdict, verify's certificate); only peak_u's absolute
  /// limits apply.
  double peak_u_relative = 0;
  /// ... or, when set, on each plant: this x the peak of the own gains on the same plant.
  bool peak_u_per_plant = false;
  bool no_divergence = true;  ///< no training rollout may diverge
  /// > 0: along every limited training run (both readings), every pole of the learned loop
  /// (control::bandwidth_polynomial at the gains of each sample) has a natural frequency below
  /// this [Hz]; 0: not constrained.
  double bandwidth_hz = 0;
  /// Per coordinate, the range no scored training run may leave (empty: none; -inf / inf for
  /// a side without a limit), as a URDF's <limit lower upper>.
  std::vector<double> joint_lower, joint_upper;

  /// How far a run whose coordinate i spanned [q_min, q_max] went past its joint limits, in the
  /// coordinate's units (< 0: inside by that much; -inf without limits on i).
  template <typename S>
  S joint_excursion(int i, const S& q_min, const S& q_max) const {
    S out(-std::numeric_limits<double>::infinity());
    if (joint_lower.empty()) return out;
    if (std::isfinite(joint_upper[i])) out = q_max - joint_upper[i];
    if (std::isfinite(joint_lower[i])) out = std::max(out, S(joint_lower[i] - q_min));
    return out;
  }
  /// Joint i's range (1 with a side unlimited): the constraint's unit of excursion.
  double joint_range(int i) const {
    const double r = joint_upper[i] - joint_lower[i];
    return std::isfinite(r) ? r : 1.0;
  }
  /// Per coordinate, the speed |q'_i| no scored training run may exceed (empty: none; 0: none
  /// on i), as a URDF's <limit velocity>.
  std::vector<double> velocity_limit;
  bool limits_velocity(int i) const { return !velocity_limit.empty() && velocity_limit[i] > 0; }
  /// How far a run whose coordinate i peaked at |q'_i| = peak went past its velocity limit, as
  /// a fraction of it (< 0: under it; -inf without a limit on i).
  template <typename S>
  S speed_excess(int i, const S& peak) const {
    if (!limits_velocity(i)) return S(-std::numeric_limits<double>::infinity());
    return peak / velocity_limit[i] - 1.0;
  }
  /// > 0: the peak ratio allowed on the held-out plants (uncertainty.holdout: the largest peak
  /// over them against the reference's largest, as compare judges a set), >= peak_u_relative:
  /// the budget plus the excess accepted on plants the optimiser never saw; 0: the budget.
  double peak_u_unseen = 0;
  /// > 0: per (case, mode), the costliest scored plant may cost at most this x the reference's
  /// costliest (over the plants where the reference converges): no worse in the tail.
  double worst_cost_relative = 0;
  /// > 0: per (case, mode), the mean settled RMS error (the error vector's, over the scored
  /// plants where both converge) at most this x the reference's: no worse once settled.
  double settled_rms_relative = 0;
  /// >= settled_rms_relative, for the verdict only: the settled-RMS ratio it accepts on the
  /// validation plants and the true plant (one of many in training), where a sum over training
  /// plants held at settled_rms_relative lands on either side of it. Alone, the verdict's
  /// allowance without a training constraint. 0: settled_rms_relative, or 1 if that is 0 too.
  double settled_rms_unseen = 0;
  /// For the verdict only: the fraction of the box certificate's i.i.d. plants allowed to
  /// diverge in any (case, mode) (0: none).
  double certificate_divergence = 0;

  /// What every user of the constraints asks, resolved once here:
  /// the peak ratio allowed on plants the tuner never saw (held-out, validation, the box):
  /// peak_u_unseen, else the budget peak_u_relative (0: no relative peak condition).
  double unseen_peak() const { return peak_u_unseen > 0 ? peak_u_unseen : peak_u_relative; }
  /// The absolute peak |u_i| a verdict holds every plant to: the actuators' own limits
  /// (peak_u_limit), else the training limits peak_u (0 or none: no limit).
  const std::vector<double>& verdict_peak_limits() const {
    return peak_u_limit.empty() ? peak_u : peak_u_limit;
  }
  /// The settled-RMS ratio a verdict accepts: settled_rms_unseen, else settled_rms_relative,
  /// else 1 (no worse than the reference once settled).
  double settled_allowance() const {
    return settled_rms_unseen > 0     ? settled_rms_unseen
           : settled_rms_relative > 0 ? settled_rms_relative
                                      : 1.0;
  }
};

}  // namespace sltune::eval

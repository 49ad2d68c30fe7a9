// One closed-loop simulation ("rollout") of the SL controller on a plant: the hot loop of sltune.
// Two readings of the paper's "RK4, sampling time 0.05 s": `continuous` integrates plant and
// learning together; `sampled` runs the controller at the samples with a zero-order hold.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include "sltune/control/sl_controller.hpp"
#include "sltune/model/any_plant.hpp"
#include "sltune/scalar.hpp"
#include "sltune/sim/scenario.hpp"

namespace ceres {
template <typename T, int N>
struct Jet;
}

namespace sltune::sim {

enum class Mode {
  /// Plant state, k1, k2 and d-hat integrated together by RK4; e2' = r'' - q'' from the plant's
  /// acceleration at each stage.
  kContinuous,
  /// Controller at the samples: e2' by backward difference, u held over the sample (ZOH),
  /// k1, k2, d-hat updated by explicit Euler; RK4 integrates the plant between samples.
  kSampled,
};

std::string_view to_string(Mode m);

/// With a drive that clips (RealLoop::saturation), a run diverges when a command exceeds this x
/// its clip: the drive keeps such an arm's state bounded, but its controller has lost it (the
/// state bound alone called a limit cycle commanding 1e7 x the baseline's torque "converged").
inline constexpr double kRunawayCommand = 100;

/// What a real arm's loop adds around the rigid plant in the `sampled` reading (docs/real-arm.md):
/// the delay between a reading and its torque, the sensing the controller sees through, the
/// drive between its command and the joint, and elastic joints. Empty vectors and zeros: none
/// (the ideal loop, today's bits). The `continuous` reading has no samples and stays the
/// paper's ideal loop: it ignores all of these.
struct RealLoop {
  int delay = 0;  ///< samples: the torque computed from the reading at t_k acts from t_{k+delay}
  std::vector<double> position_resolution;  ///< per coordinate: the encoder's step (0: exact)
  std::vector<double> position_noise;       ///< per coordinate: std of white noise on q
  /// The velocity the controller sees: the measured q' (with velocity_noise), or the backward
  /// difference of the measured q through a first-order low-pass of velocity_cutoff Hz
  /// (libfranka's lowpassFilter; 0: unfiltered).
  bool differenced = false;
  std::vector<double> velocity_noise;  ///< per coordinate: std of white noise on q'
  double velocity_cutoff = 0;          ///< Hz
  std::uint64_t seed = 1;              ///< of the noise: (seed, plant, case, sample, joint)
  double lag = 0;                      ///< s: a first-order lag from command to torque
  std::vector<double> rate_limit;      ///< per coordinate, N m/s (libfranka's limitRate)
  std::vector<double> saturation;      ///< per coordinate, N m: the drive clips (0: none)
  bool elastic = false;  ///< the true plant's joints are elastic (model::UrdfRobotT::elastic)

  bool noisy() const { return any(position_noise) || any(velocity_noise); }
  bool senses() const { return noisy() || any(position_resolution) || differenced; }
  bool drives() const { return lag > 0 || any(rate_limit) || any(saturation); }
  bool active() const { return delay > 0 || senses() || drives() || elastic; }
  static bool any(const std::vector<double>& v) {
    for (double x : v)
      if (x > 0) return true;
    return false;
  }
};

/// Time grid and divergence rule shared by every case of a problem.
struct SimSettings {
  double step = 0.05;          ///< RK4 step and sampling time [s]
  int steps = 1400;            ///< horizon = steps * step
  double settling_time = 0;    ///< start of the "settled" statistics window [s]
  double max_abs_state = 1e3;  ///< a run diverges when any |q_i| or |q'_i| exceeds this
  Mode mode = Mode::kContinuous;
  /// RK4 steps per sample (sampled: of the plant under the held u; continuous: of the whole
  /// closed loop), each of step / substeps; 0 (a problem file's `auto`): as many as the plant
  /// simulated needs (sim::substeps). The fast rollout takes its count from its CaseGrid.
  int substeps = 1;
  /// > 0, sampled: also measure the sampled loop's margin at this gain margin
  /// (RolloutResult::sampled_margin_min; control::sampled_loop).
  double sampled_gain = 0;
  /// > 0: also measure the learned loop's bandwidth margin against this natural frequency
  /// [rad/s] (RolloutResult::bandwidth_margin_min; control::bandwidth_polynomial).
  double bandwidth = 0;
  RealLoop loop;  ///< sampled: the real arm's loop around the plant

  double horizon() const { return step * steps; }
};

/// The error on a pulsed coordinate counts as recovered within this of its pre-pulse level.
inline constexpr double kRecoveryTolerance = 1e-3;

/// Error statistics over a window of samples (ISE by the trapezoidal rule on the sample grid).
template <typename T>
struct ErrorStats {
  VecX<T> ise;      ///< integral of e_i^2 dt per coordinate
  VecX<T> sum_sq;   ///< sum of e_i^2 over the window's samples
  VecX<T> max_abs;  ///< max |e_i|
  int samples = 0;
};

/// What a rollout reports. A diverged run is data: `diverged`, `t_fail`, and statistics over the
/// samples before the failure (all finite).
template <typename T>
struct RolloutResult {
  bool diverged = false;
  double t_fail = std::numeric_limits<double>::quiet_NaN();
  int samples = 0;  ///< samples recorded (steps + 1 unless diverged)
  ErrorStats<T> whole, settled;
  VecX<T> peak_u;        ///< max |u_i| over the samples
  VecX<T> q_min, q_max;  ///< the range of each coordinate over the samples
  VecX<T> peak_qd;       ///< max |q'_i| of the true plant (the link side) over the samples
  VecX<T> effort;        ///< integral of u_i^2 dt (trapezoidal)
  VecX<T> final_error;
  T final_k1{}, final_k2{};
  VecX<T> final_dhat;
  T margin0{}, margin_min{};  ///< condition (21) margin at the initial gains, and its minimum
  /// With SimSettings::sampled_gain (sampled): the smallest margin of the sampled loop at that
  /// gain margin over the samples (> 0: stable there; sim's sampled_margin); else +inf.
  T sampled_margin_min{std::numeric_limits<double>::infinity()};
  /// With SimSettings::bandwidth: the smallest margin of the learned loop's bandwidth against
  /// it over the samples (> 0: every pole of the continuous reading's loop slower at every
  /// sample; sim's schur_margin of control::bandwidth_polynomial); else +inf.
  T bandwidth_margin_min{std::numeric_limits<double>::infinity()};
  /// With a disturbance pulse (when asked for; 0 otherwise and for a diverged run): the largest
  /// |e| on the first pulse's coordinate from its start, and the time from its start until |e|
  /// stays within kRecoveryTolerance of its level over the 5 s before it (infinite if never).
  double pulse_peak = 0, recovery = 0;
};

/// Optional per-sample record, allocated before the run. Row k holds
/// t, q(n), q'(n), r(n), u(n), k1, k2, d_hat(n) and, with `loop` (a problem with a real loop,
/// SimSettings::loop), what the controller read and the joint got: q_meas(n), q'_meas(n),
/// torque(n) (in the continuous reading, which has no loop, q, q' and u again).
struct Trace {
  int dof = 0;
  bool loop = false;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;
  int used = 0;

  Trace(int n, int capacity, bool with_loop = false)
      : dof(n), loop(with_loop), rows(capacity, 1 + 5 * n + 2 + (with_loop ? 3 * n : 0)) {}
};

/// Runs one case: the reference implementation (plain, one plant at a time, every stage
/// evaluated from the scenario). `truth` is the plant simulated, `nominal` the model inside the
/// controller; settings.substeps 0 is resolved by sim::substeps on `truth`. Never throws, never
/// allocates inside the time loop; `trace` (if given) needs settings.steps + 1 rows. Fills
/// pulse_peak and recovery.
template <class Plant, typename T>
RolloutResult<T> rollout(const Plant& truth, const Plant& nominal, const Scenario& scenario,
                         const SimSettings& settings, const control::Design<T>& design,
                         Trace* trace = nullptr);

using Jet8 = ceres::Jet<double, 8>;

/// The explicit instantiations of rollout for the plant model::P (T = double and Jet8), with
/// `EXTERN` empty (rollout.cpp, for every plant of SLTUNE_PLANTS) or `extern` (here).
#define SLTUNE_ROLLOUT_TEMPLATES(P, EXTERN)  \
  SLTUNE_ROLLOUT_TEMPLATE(P, double, EXTERN) \
  SLTUNE_ROLLOUT_TEMPLATE(P, Jet8, EXTERN)
#define SLTUNE_ROLLOUT_TEMPLATE(P, T, EXTERN)                                                \
  EXTERN template RolloutResult<T> rollout<model::P, T>(const model::P&, const model::P&,    \
                                                        const Scenario&, const SimSettings&, \
                                                        const control::Design<T>&, Trace*);
#define SLTUNE_ROLLOUT_EXTERN(P) SLTUNE_ROLLOUT_TEMPLATES(P, extern)
SLTUNE_PLANTS(SLTUNE_ROLLOUT_EXTERN)
#undef SLTUNE_ROLLOUT_EXTERN

}  // namespace sltune::sim

// A problem's true plant stepped one sample at a time, as the sampled reading runs it: the plant
// half of the reference rollout (sim::rollout), for a controller outside sltune to drive (Python's
// sltune.Robot, a test rig). read() is what the controller reads at the sample (through the real
// loop's sensing, SimSettings::loop), step(u) the sample under command u (through its delay and
// drive, with elastic joints' motors, the problem's RK4 substeps and the case's disturbance). A
// sltune::control::SampledController stepped on read() and writing step() reproduces
// `sltune simulate`'s sampled trace bit for bit.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <variant>

#include "sltune/model/any_plant.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/real_loop.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::sim {

template <class Plant, typename T = double>
class Robot {
 public:
  static constexpr int N = Plant::kDof;
  using V = Vec<T, N>;
  static constexpr bool kCanFlex = requires(const Plant& p) { p.elastic(); };

  /// `truth` at the scenario's initial state; `n_sub` RK4 steps per sample of `set.step`.
  /// `sc` and `set` must outlive the robot.
  Robot(const Plant& truth, const Scenario& sc, const SimSettings& set, int n_sub);

  /// What the controller reads at this sample: call once per sample, before step().
  void read(V& q_meas, V& qd_meas);
  /// The command of this sample: its torque reaches the joint through the delay and the drive.
  void command(const V& u);
  /// Integrates the sample under the torque command() set: to the next sample.
  void advance();
  void step(const V& u) {
    command(u);
    advance();
  }
  /// The torque at the joint at this sample's start (after command(): the one it gets).
  V torque() const { return loop_.torque(0); }
  const V& q() const { return q_; }
  const V& qd() const { return qd_; }
  int sample() const { return k_; }
  /// The last command exceeded kRunawayCommand x the drive's clip: the run diverged.
  bool runaway() const { return !Lanes<T>::all(loop_.within()); }

 private:
  Plant link_;                 ///< the plant; with elastic joints its link side
  std::optional<Plant> held_;  ///< link_ with the case's part in its hand (Scenario::grasp)
  const Plant& plant_at(double t) const;
  const Scenario& sc_;
  const SimSettings& set_;
  int n_sub_;
  std::uint64_t key_;
  LoopRun<T, N> loop_;
  bool elastic_;
  std::array<double, N> motor_{};
  V q_, qd_, th_ = V::Zero(), thd_ = V::Zero();
  int k_ = 0;
};

/// A Robot of any plant of SLTUNE_PLANTS (its size known at run time), over spans of dof()
/// numbers, owning its scenario and settings. Throws ArgumentError for a span of another size.
class AnyRobot {
 public:
  /// Case `c` of `problem` on plant `truth` (the problem's true plant, or another of its kind),
  /// with the substeps the sampled reading takes on it (sim::substeps).
  AnyRobot(const Problem& problem, int c, const model::AnyPlant& truth);
  int dof() const { return dof_; }
  double sample_time() const { return set_->step; }
  int sample() const;
  int substeps() const { return n_sub_; }
  /// Back to the case's initial state (and the loop's start).
  void reset();
  void read(VecX<double>& q_meas, VecX<double>& qd_meas);
  void step(std::span<const double> u);
  VecX<double> q() const;
  VecX<double> qd() const;
  VecX<double> torque() const;
  /// The true state left the divergence bound (SimSettings::max_abs_state) or is not finite,
  /// or the last command ran away (Robot::runaway).
  bool diverged() const;

 private:
  std::shared_ptr<const Scenario> sc_;
  std::shared_ptr<const SimSettings> set_;
  model::AnyPlant truth_;
  int dof_ = 0, n_sub_ = 1;
  template <class P>
  using Of = std::optional<Robot<P>>;  ///< empty only before reset()
#define SLTUNE_ROBOT_OF(P) , Of<model::P>
  model::VariantAfter<void SLTUNE_PLANTS(SLTUNE_ROBOT_OF)> robot_;
#undef SLTUNE_ROBOT_OF
};

#define SLTUNE_ROBOT_TEMPLATE(P, EXTERN) EXTERN template class Robot<model::P, double>;
#define SLTUNE_ROBOT_EXTERN(P) SLTUNE_ROBOT_TEMPLATE(P, extern)
SLTUNE_PLANTS(SLTUNE_ROBOT_EXTERN)
#undef SLTUNE_ROBOT_EXTERN

}  // namespace sltune::sim

// AnyRobot: sim::Robot of whichever plant a problem has (the Robot itself is instantiated with
// the rollouts, src/sim/rollout_impl.hpp).
#include "sltune/sim/robot.hpp"

#include <cmath>
#include <string>

#include "sltune/error.hpp"
#include "sltune/sim/substeps.hpp"

namespace sltune::sim {
namespace {

/// Calls f on the robot `r` holds.
template <class Variant, class F>
decltype(auto) on(Variant& r, F&& f) {
  return std::visit(
      [&](auto& robot) -> decltype(auto) {
        SLTUNE_DEMAND(robot.has_value());
        return f(*robot);
      },
      r);
}

template <class V>
VecX<double> dynamic(const V& v) {
  return VecX<double>(v);
}

}  // namespace

AnyRobot::AnyRobot(const Problem& problem, int c, const model::AnyPlant& truth) : truth_(truth) {
  if (c < 0 || c >= static_cast<int>(problem.cases.size()))
    throw ArgumentError("Robot: no case " + std::to_string(c) + " in problem " + problem.name);
  if (truth.index() != problem.truth.index())
    throw ArgumentError("Robot: the plant is not of the problem's kind");
  SimSettings s = problem.settings;
  s.mode = Mode::kSampled;
  sc_ = std::make_shared<const Scenario>(problem.cases[c]);
  set_ = std::make_shared<const SimSettings>(std::move(s));
  n_sub_ = sim::substeps(truth_, *sc_, *set_, Mode::kSampled);
  dof_ = problem.dof();
  reset();
}

void AnyRobot::reset() {
  std::visit(
      [&](const auto& plant) {
        using P = std::decay_t<decltype(plant)>;
        robot_.template emplace<Of<P>>().emplace(plant, *sc_, *set_, n_sub_);
      },
      truth_);
}

int AnyRobot::sample() const {
  return on(robot_, [](const auto& r) { return r.sample(); });
}

void AnyRobot::read(VecX<double>& q_meas, VecX<double>& qd_meas) {
  on(robot_, [&](auto& r) {
    typename std::decay_t<decltype(r)>::V qm, qdm;
    r.read(qm, qdm);
    q_meas = qm;
    qd_meas = qdm;
  });
}

void AnyRobot::step(std::span<const double> u) {
  if (u.size() != static_cast<size_t>(dof_))
    throw ArgumentError("Robot.step: u has " + std::to_string(u.size()) + " numbers; expected " +
                        std::to_string(dof_) + ", one per joint");
  on(robot_, [&](auto& r) {
    using V = typename std::decay_t<decltype(r)>::V;
    r.step(V(Eigen::Map<const V>(u.data())));
  });
}

VecX<double> AnyRobot::q() const {
  return on(robot_, [](const auto& r) { return dynamic(r.q()); });
}

VecX<double> AnyRobot::qd() const {
  return on(robot_, [](const auto& r) { return dynamic(r.qd()); });
}

VecX<double> AnyRobot::torque() const {
  return on(robot_, [](const auto& r) { return dynamic(r.torque()); });
}

bool AnyRobot::diverged() const {
  const VecX<double> x = q(), v = qd();
  for (int i = 0; i < dof_; ++i)
    if (!(std::abs(x(i)) <= set_->max_abs_state) || !(std::abs(v(i)) <= set_->max_abs_state))
      return true;
  return on(robot_, [](const auto& r) { return r.runaway(); });
}

}  // namespace sltune::sim

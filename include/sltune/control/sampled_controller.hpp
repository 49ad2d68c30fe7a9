// The SL controller as a robot's control loop runs it: the `sampled` reading of the rollout
// (sim::Mode::kSampled) one sample at a time, so that a deployed controller computes, bit for
// bit, the u its gains were scored with. Header-only; step() allocates nothing.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <variant>

#include "sltune/control/sl_controller.hpp"
#include "sltune/error.hpp"
#include "sltune/model/any_plant.hpp"
#include "sltune/scalar.hpp"

namespace sltune::control {

/// The SL law (8) on a nominal `Plant`, sampled at step h: each step() takes the measured state
/// and the reference at the sample and returns u, held until the next; e2' is the backward
/// difference of e2 (zero at the first sample), and k1, k2, d_hat follow (13)-(14) by explicit
/// Euler, as src/sim/rollout_impl.hpp's sampled reading does (the same operations in the same
/// order).
template <class Plant>
class SampledController {
 public:
  static constexpr int kDof = Plant::kDof;
  using V = Vec<double, kDof>;

  /// `design` (its k1_0, k2_0 the initial gains), the sample time `h` [s] > 0, the controller's
  /// model of the robot and the initial d_hat.
  SampledController(const Design<double>& design, double h, Plant nominal,
                    const V& dhat0 = V::Zero())
      : d_(design), h_(h), nominal_(std::move(nominal)), dhat0_(dhat0) {
    if (!(h > 0)) throw ArgumentError("SampledController: expected a sample time h > 0");
    reset();
  }

  /// u at this sample from the joint positions q, velocities q', and the reference r, r', r''
  /// at the same time; then the learning step to the next sample.
  V step(const V& q, const V& qd, const V& r, const V& rd, const V& rdd) {
    const V e1 = r - q, e2 = rd - qd;
    const V e2dot = first_ ? V::Zero().eval() : ((e2 - e2_prev_) / h_).eval();
    const auto config = nominal_.config(q);
    const V u = sl_control(nominal_, config, qd, e1, e2, rdd, k1_, k2_, dhat_);
    const auto rates = learning_rates(d_, e1, e2, e2dot);
    k1_ += h_ * rates.k1dot;
    k2_ += h_ * rates.k2dot;
    dhat_ += h_ * rates.dhatdot;
    e2_prev_ = e2;
    first_ = false;
    return u;
  }

  /// The nominal model's gravity torques g(q): its bias at rest (the friction laws vanish at
  /// q' = 0), for a driver that adds gravity compensation of its own and so must be sent
  /// step()'s u minus gravity(q).
  V gravity(const V& q) const {
    const auto config = nominal_.config(q);
    const V zero = V::Zero();
    if constexpr (requires { nominal_.inverse_dynamics(config, zero, zero); }) {
      return nominal_.inverse_dynamics(config, zero, zero);
    } else {
      Mat<double, kDof> M;
      V F;
      nominal_.dynamics(config, zero, M, F);
      return F;
    }
  }

  /// Back to the state before the first sample (k1_0, k2_0, the initial d_hat).
  void reset() {
    k1_ = d_.k1_0;
    k2_ = d_.k2_0;
    dhat_ = dhat0_;
    e2_prev_ = V::Zero();
    first_ = true;
  }

  /// The gains and disturbance estimate the next step() uses.
  double k1() const { return k1_; }
  double k2() const { return k2_; }
  const V& dhat() const { return dhat_; }
  double sample_time() const { return h_; }
  const Design<double>& design() const { return d_; }
  const Plant& nominal() const { return nominal_; }

 private:
  Design<double> d_;
  double h_;
  Plant nominal_;
  V dhat0_;
  double k1_ = 0, k2_ = 0;
  V dhat_, e2_prev_;
  bool first_ = true;
};

namespace detail {
/// The vector V of a span of as many numbers; ArgumentError naming the call, the argument and
/// the expected length otherwise.
template <class V>
V typed(std::span<const double> x, const char* call, const char* name) {
  constexpr int n = V::RowsAtCompileTime;
  if (x.size() != static_cast<size_t>(n))
    throw ArgumentError(std::string("SampledController::") + call + ": " + name + " has " +
                        std::to_string(x.size()) + " numbers; expected " + std::to_string(n) +
                        ", one per joint");
  return V(Eigen::Map<const V>(x.data()));
}
}  // namespace detail

/// A SampledController of any plant of SLTUNE_PLANTS (its size known at run time: a URDF's
/// joint count), stepped through spans of dof() numbers. step() allocates nothing either.
class AnySampledController {
 public:
  template <class Plant>
  explicit AnySampledController(SampledController<Plant> c) : c_(std::move(c)) {}

  /// The controller of `nominal`, whichever plant it holds.
  static AnySampledController of(const model::AnyPlant& nominal, const Design<double>& design,
                                 double h) {
    return std::visit(
        [&](const auto& plant) {
          return AnySampledController(SampledController(design, h, plant));
        },
        nominal);
  }

  int dof() const {
    return std::visit([](const auto& c) { return c.kDof; }, c_);
  }
  double sample_time() const {
    return std::visit([](const auto& c) { return c.sample_time(); }, c_);
  }
  double k1() const {
    return std::visit([](const auto& c) { return c.k1(); }, c_);
  }
  double k2() const {
    return std::visit([](const auto& c) { return c.k2(); }, c_);
  }
  VecX<double> dhat() const {
    return std::visit([](const auto& c) { return VecX<double>(c.dhat()); }, c_);
  }
  void reset() {
    std::visit([](auto& c) { c.reset(); }, c_);
  }

  /// SampledController::step on spans of dof() numbers each; ArgumentError naming the
  /// expected length otherwise.
  VecX<double> step(std::span<const double> q, std::span<const double> qd,
                    std::span<const double> r, std::span<const double> rd,
                    std::span<const double> rdd) {
    return std::visit(
        [&](auto& c) {
          using V = typename std::decay_t<decltype(c)>::V;
          auto in = [](std::span<const double> x, const char* name) {
            return detail::typed<V>(x, "step", name);
          };
          // One declaration, its declarators in order: the first argument of a wrong size is
          // the one named (a call's arguments are evaluated in no set order).
          const V vq = in(q, "q"), vqd = in(qd, "qdot"), vr = in(r, "r"), vrd = in(rd, "rdot"),
                  vrdd = in(rdd, "rddot");
          return VecX<double>(c.step(vq, vqd, vr, vrd, vrdd));
        },
        c_);
  }

  /// SampledController::gravity on a span of dof() numbers.
  VecX<double> gravity(std::span<const double> q) const {
    return std::visit(
        [&](const auto& c) {
          using V = typename std::decay_t<decltype(c)>::V;
          return VecX<double>(c.gravity(detail::typed<V>(q, "gravity", "q")));
        },
        c_);
  }

  /// The typed controller when it is of `Plant`, else nullptr.
  template <class Plant>
  SampledController<Plant>* get() {
    return std::get_if<SampledController<Plant>>(&c_);
  }

 private:
#define SLTUNE_CONTROLLER_AFTER_COMMA(P) , SampledController<model::P>
  model::VariantAfter<void SLTUNE_PLANTS(SLTUNE_CONTROLLER_AFTER_COMMA)> c_;
#undef SLTUNE_CONTROLLER_AFTER_COMMA
};

}  // namespace sltune::control

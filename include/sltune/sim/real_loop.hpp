// The real arm's loop around the plant in the sampled reading (sim::RealLoop): what the
// controller reads of the true state (sensing), what torque reaches the joint from its command
// (delay, rate limit, clipping, lag), and the elastic joint's motor side. The reference rollout,
// the fast one and a user's own simulated robot (examples/deploy_loop.cpp) share it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

#include "sltune/control/sl_controller.hpp"
#include "sltune/model/plant.hpp"
#include "sltune/sim/lanes.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::sim {

/// splitmix64's finaliser: the counter-based generator's one step.
inline std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/// The key of a plant: its parameters' bits (the same plant, the same noise, wherever it runs).
template <class Params>
std::uint64_t plant_key(const Params& p) {
  std::uint64_t h = 0x5171e5eedull;
  for (const double x : p) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    h = mix(h ^ b);
  }
  return h;
}

/// The key of a case: its name's bits (FNV-1a).
inline std::uint64_t case_key(std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : name) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return h;
}

/// A standard normal number that is a function of `key` alone (Box-Muller on two uniforms).
inline double normal(std::uint64_t key) {
  const std::uint64_t a = mix(key), b = mix(a);
  const double u1 = static_cast<double>((a >> 11) + 1) * 0x1p-53;  // (0, 1]
  const double u2 = static_cast<double>(b >> 11) * 0x1p-53;        // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

/// The loop of one run (every lane of T: one plant each). It allocates nothing without a lag
/// (with one, the lag's weights before the time loop); inside the time loop, nothing.
template <typename T, int N>
class LoopRun {
 public:
  using L = Lanes<T>;
  using V = Vec<T, N>;
  static constexpr int W = L::kWidth;

  /// `plant_keys`: W keys, lane l's plant_key; `substeps` RK4 steps per sample of `set.step`.
  LoopRun(const SimSettings& set, const Scenario& sc, int substeps, const std::uint64_t* plant_keys)
      : loop_(set.loop), h_(set.step), ring_size_(set.loop.delay + 1) {
    const std::uint64_t c = case_key(sc.name);
    for (int l = 0; l < W; ++l) keys_[l] = mix(mix(mix(loop_.seed) ^ plant_keys[l]) ^ c);
    if (loop_.lag > 0)
      for (int s = 0; s <= 2 * substeps; ++s)  // grid point s is at t_k + s (h / substeps) / 2
        weight_.push_back(std::exp(-(s * (h_ / substeps) / 2) / loop_.lag));
    alpha_ = loop_.velocity_cutoff > 0 ? h_ / (h_ + 1.0 / (2 * M_PI * loop_.velocity_cutoff)) : 1;
  }

  /// What the controller reads at sample k of the true (q, q'): qm, qdm. Noise and quantisation
  /// are a fixed realisation (a Jet's derivatives are the true signal's).
  void measure(int k, const V& q, const V& qd, V& qm, V& qdm) {
    qm = q;
    qdm = qd;
    for (int i = 0; i < N; ++i) {
      const double res = at(loop_.position_resolution, i), sq = at(loop_.position_noise, i),
                   sv = at(loop_.velocity_noise, i);
      if (res > 0 || sq > 0) {
        alignas(64) double delta[W];
        for (int l = 0; l < W; ++l) {
          const double v = value_of(L::get(q(i), l));
          double m = v + (sq > 0 ? sq * normal(key(l, k, i, 0)) : 0.0);
          if (res > 0) m = res * std::round(m / res);
          delta[l] = m - v;
        }
        qm(i) = q(i) + L::from(delta);
      }
      if (!loop_.differenced && sv > 0) {
        alignas(64) double noise[W];
        for (int l = 0; l < W; ++l) noise[l] = sv * normal(key(l, k, i, 1));
        qdm(i) = qd(i) + L::from(noise);
      }
    }
    if (loop_.differenced) {
      if (k > 0) qdm = (alpha_ * ((qm - qm_prev_) / h_) + (1 - alpha_) * qdm_prev_).eval();
      qm_prev_ = qm;
      qdm_prev_ = qdm;
    }
  }

  /// The controller's command at this sample; the torque the joint gets over the sample
  /// follows (torque()). Before the first command has come through the delay, the drive applies
  /// the first one: a drive that held the arm at rest until the controller started.
  void command(const V& u) {
    within_ = L::greater(T(1.0), T(0.0));
    for (int i = 0; i < N; ++i)
      if (const double s = at(loop_.saturation, i); s > 0)
        within_ = L::both(within_, L::greater(T(kRunawayCommand * s), L::abs(u(i))));
    if (!started_)
      for (int s = 0; s < ring_size_; ++s) ring_[s] = u;
    ring_[head_] = u;
    head_ = (head_ + 1) % ring_size_;
    V c = ring_[head_];  // the oldest: the command of `delay` samples ago
    for (int i = 0; i < N; ++i) {
      if (const double r = at(loop_.rate_limit, i); r > 0 && started_) {  // libfranka limitRate
        const T step(r * h_);
        c(i) = sent_(i) + L::min(L::max(T(c(i) - sent_(i)), T(-step)), step);
      }
      if (const double s = at(loop_.saturation, i); s > 0) c(i) = L::min(L::max(c(i), T(-s)), T(s));
    }
    sent_ = c;
    if (!started_) applied_ = c;
    started_ = true;
  }

  /// The lanes whose last command stayed within kRunawayCommand x the drive's clip (all
  /// without one); the others diverged.
  typename L::Mask within() const { return within_; }
  /// The torque at grid point s of the sample (0: t_k, 2 substeps: t_{k+1}, odd: midpoints).
  V torque(int s) const {
    if (weight_.empty()) return sent_;
    return (sent_ + weight_[s] * (applied_ - sent_)).eval();
  }
  /// The sample ends at grid point `last` (2 substeps): the lag's state moves on.
  void end_sample(int last) {
    if (!weight_.empty()) applied_ = torque(last);
  }

 private:
  static double at(const std::vector<double>& v, int i) { return v.empty() ? 0.0 : v[i]; }
  std::uint64_t key(int l, int k, int joint, int channel) const {
    return mix(keys_[l] ^ mix((static_cast<std::uint64_t>(k) << 16) ^ (joint << 1) ^ channel));
  }

  const RealLoop& loop_;
  double h_, alpha_;
  std::uint64_t keys_[W];
  std::vector<double> weight_;  ///< e^(-(t - t_k) / lag) at the sample's grid points
  std::array<V, control::kMaxDelay + 1> ring_;  ///< the delay line: its first ring_size_ slots
  int ring_size_;
  int head_ = 0;
  bool started_ = false;
  typename L::Mask within_ = L::greater(T(1.0), T(0.0));
  V sent_, applied_;  ///< the drive's target this sample; the torque at t_k
  V qm_prev_, qdm_prev_;
};

/// The initial motor state of elastic joints: the spring holds the link's load F(q0, q0')
/// (theta0 = q0 + F / K, theta0' = q0'), as on an arm held at rest before the controller starts.
template <class Link, typename T, int N = Link::kDof>
void elastic_start(const Link& link, const Vec<T, N>& q, const Vec<T, N>& qd, Vec<T, N>& theta,
                   Vec<T, N>& thetad) {
  Mat<T, N> M;
  Vec<T, N> F;
  link.dynamics(link.config(q), qd, M, F);
  for (int i = 0; i < N; ++i) theta(i) = q(i) + F(i) / link.stiffness(i);
  thetad = qd;
}

/// The accelerations of Spong's elastic joint (link: M q'' + F = tau_J + M d; motor:
/// B theta'' + tau_J = u, tau_J = K (theta - q) + D (theta' - q')) at state z = (q, q', theta,
/// theta') under the motor torque u. `link` is the link side (model::UrdfRobotT::link_side),
/// `motor` the motor inertias B, `config` q's trigonometry; `pushed(tau_J)`: what acts on the
/// links, tau_J plus the pushes (Disturbance::pushed).
template <class Link, class Motor, typename T, typename D, class Pushed, int N = Link::kDof>
Vec<T, 4 * N> elastic_rates(const Link& link, const Motor& motor,
                            const typename Link::template Config<T>& config, const Vec<T, 4 * N>& z,
                            const Vec<T, N>& u, const Vec<D, N>& d, const Pushed& pushed) {
  Vec<T, N> tau;
  for (int i = 0; i < N; ++i)
    tau(i) = link.stiffness(i) * (z(2 * N + i) - z(i)) +
             link.transmission_damping(i) * (z(3 * N + i) - z(N + i));
  Vec<T, 4 * N> dz;
  dz.template segment<N>(0) = z.template segment<N>(N);
  dz.template segment<N>(N) =
      model::acceleration(link, config, Vec<T, N>(z.template segment<N>(N)), pushed(tau), d);
  dz.template segment<N>(2 * N) = z.template segment<N>(3 * N);
  for (int i = 0; i < N; ++i) dz(3 * N + i) = (u(i) - tau(i)) / motor[i];
  return dz;
}

}  // namespace sltune::sim

// Internal: the definitions of the fast rollout (sltune/sim/fast_rollout.hpp), one kernel
// templated on the scalar, for one plant (double, Jet) and for a SIMD batch of plants (Batch, one
// plant per lane). Included by the files that instantiate it: fast_rollout.cpp (the closed-form
// plants) and the files generated from urdf_instances.cpp.in (groups of URDF sizes), so they
// compile in parallel.
#pragma once

#include <ceres/jet.h>

#include <algorithm>

#include "rollout_stats.hpp"
#include "simd.hpp"
#include "sltune/error.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/real_loop.hpp"
#include "sltune/sim/rk4.hpp"

namespace sltune::sim {
namespace {

/// The disturbance of one lane (P: its scalar): its scenario's constant and pulse magnitudes,
/// with the pulse timing shared by every lane.
template <typename P, int N>
struct LaneDisturbance {
  Vec<P, N> constant;
  std::vector<P> magnitude;              ///< per pulse
  std::vector<Vec<P, 3>> force, moment;  ///< per push
  const std::vector<Pulse>* pulses;      ///< timing and coordinate
  const std::vector<LinkPush>* pushes;   ///< timing and link
  bool pushing = false;                  ///< Disturbance::pushing

  /// The scenarios' of `lanes` lanes (one case: the same timing), scalar P from each lane's
  /// value by gather.
  template <class Gather>
  LaneDisturbance(const Scenario* const* sc, Gather&& gather)
      : pulses(&sc[0]->disturbance.pulses),
        pushes(&sc[0]->disturbance.pushes),
        pushing(sc[0]->disturbance.pushing()) {
    for (int i = 0; i < N; ++i)
      constant(i) = gather([&](int l) { return sc[l]->disturbance.constant[i]; });
    for (size_t j = 0; j < pulses->size(); ++j)
      magnitude.push_back(gather([&](int l) { return sc[l]->disturbance.pulses[j].magnitude; }));
    for (size_t j = 0; j < pushes->size(); ++j) {
      Vec<P, 3> f, n;
      for (int a = 0; a < 3; ++a) {
        f(a) = gather([&](int l) { return sc[l]->disturbance.pushes[j].force(a); });
        n(a) = gather([&](int l) { return sc[l]->disturbance.pushes[j].moment(a); });
      }
      force.push_back(f);
      moment.push_back(n);
    }
  }

  Vec<P, N> at(double t) const {  // as Disturbance::at
    Vec<P, N> d = constant;
    for (size_t j = 0; j < pulses->size(); ++j) {
      const Pulse& p = (*pulses)[j];
      if (!p.torque && p.t0 <= t && t < p.t1) d(p.coord) += magnitude[j];
    }
    return d;
  }

  template <class Plant, typename T>
  Vec<T, N> pushed(const Plant& plant, const typename Plant::template Config<T>& k,
                   const Vec<T, N>& u, double t) const {  // as Disturbance::pushed
    if (!pushing) return u;
    return add_pushes<Plant, T, N>(
        plant, k, u, t, *pulses, *pushes, [&](size_t j) { return magnitude[j]; },
        [&](size_t j) { return force[j]; }, [&](size_t j) { return moment[j]; });
  }
};

template <int N>
Vec<double, N> grid_at(const std::vector<double>& v, int g) {
  return Eigen::Map<const Vec<double, N>>(v.data() + static_cast<size_t>(g) * N);
}

/// Lanes that stay alive: those of `alive` whose state entries are all finite, the first
/// `bounded` of them also within `bound`.
template <typename T, int S>
typename Lanes<T>::Mask still_alive(typename Lanes<T>::Mask alive, const Vec<T, S>& z, int bounded,
                                    double bound) {
  for (int i = 0; i < S; ++i) alive = Lanes<T>::both(alive, Lanes<T>::ok(z(i), i < bounded, bound));
  return alive;
}

/// The sampled reading with a real arm's loop (SimSettings::loop): the controller reads through
/// the sensing, its torque reaches the joint through the delay and the drive, and elastic joints
/// add the motors' state (theta, theta'). Costs and limits are the true signals'. `keys`: each
/// lane's plant key (the noise's).
template <class Plant, typename T, typename P, typename D>
void run_loop(const typename Plant::template With<P>& truth, const Plant& nominal,
              const LaneDisturbance<P, Plant::kDof>& dist, const Scenario& sc, const CaseGrid& g,
              const SimSettings& set, const control::Design<D>& d, Accumulator<T, Plant::kDof>& acc,
              const std::uint64_t* keys) {
  constexpr int N = Plant::kDof;
  using L = Lanes<T>;
  using V = Vec<T, N>;
  using Vd = Vec<double, N>;
  const double h = set.step;
  const int K = set.steps, n_sub = g.substeps;
  const double hs = h / n_sub;
  typename L::Mask alive(true);
  LoopRun<T, N> loop(set, sc, n_sub, keys);
  // The link side of an elastic arm (the armature behind the spring) and the motors' inertia.
  constexpr bool kCanFlex = requires { truth.elastic(); };
  auto link = truth;
  std::array<P, N> motor;
  bool elastic = false;
  if constexpr (kCanFlex)
    if (set.loop.elastic) {
      elastic = true;
      link = truth.link_side();
      link.freeze();
      for (int i = 0; i < N; ++i) motor[i] = truth.armature(i);
    }
  const HandPlant<std::decay_t<decltype(link)>> hand(link, sc.grasp);  // link: truth if rigid

  // y = (q, q', k1, k2, d_hat, theta, theta'): (q, q') and, elastic, (theta, theta') through RK4.
  constexpr int S = 5 * N + 2;
  using Y = Vec<T, S>;
  using Z = Vec<T, 4 * N>;
  Y y = Y::Zero();
  for (int i = 0; i < N; ++i) {
    y(i) = T(sc.q0[i]);
    y(N + i) = T(sc.qd0[i]);
    y(2 * N + 2 + i) = T(sc.dhat0[i]);
  }
  y(2 * N) = T(d.k1_0);
  y(2 * N + 1) = T(d.k2_0);
  if constexpr (kCanFlex)
    if (elastic) {
      V th, thd;
      elastic_start(hand.at(0.0), V(y.template segment<N>(0)), V(y.template segment<N>(N)), th,
                    thd);
      y.template segment<N>(3 * N + 2) = th;
      y.template segment<N>(4 * N + 2) = thd;
    }
  if (set.sampled_gain > 0) acc.track_sampled(d, set.sampled_gain);
  V e2_prev = V::Zero();
  for (int k = 0;; ++k) {
    const V qk = y.template segment<N>(0), qdk = y.template segment<N>(N);
    const V dh = y.template segment<N>(2 * N + 2);
    const T k1 = y(2 * N), k2 = y(2 * N + 1);
    const int gk = 2 * k * n_sub;
    V qm, qdm;
    loop.measure(k, qk, qdk, qm, qdm);
    const Vd rdd = grid_at<N>(g.rdd, gk);
    const V r = grid_at<N>(g.r, gk).template cast<T>();
    const V e1 = r - qm, e2 = grid_at<N>(g.rd, gk).template cast<T>() - qdm;
    const V e2dot = k == 0 ? V::Zero().eval() : ((e2 - e2_prev) / h).eval();
    const V u = control::sl_control(nominal, nominal.config(qm), qdm, e1, e2, rdd, k1, k2, dh);
    acc.add(alive, k, qk, qdk, V(r - qk), u, k1, k2, dh, control::condition21_margin(d, k1, k2));
    if (k == K) return;
    const auto rates = control::learning_rates(d, e1, e2, e2dot);
    e2_prev = e2;
    loop.command(u);
    Y next = y;
    bool stepped = false;
    if constexpr (kCanFlex)
      if (elastic) {
        auto f = [&](int gi, const Z& zs) {
          const auto& plant = hand.at(g.t[gi]);
          const auto k = nominal.config(V(zs.template segment<N>(0)));
          return elastic_rates(plant, motor, k, zs, loop.torque(gi - gk), dist.at(g.t[gi]),
                               [&](const V& tau) { return dist.pushed(plant, k, tau, g.t[gi]); });
        };
        Z z;
        z << qk, qdk, y.template segment<2 * N>(3 * N + 2);
        for (int j = 0; j < n_sub; ++j) {
          const int gj = gk + 2 * j;
          z = rk4_step(f, gj + 1, gj + 2, z, hs, f(gj, z));
        }
        next.template segment<2 * N>(0) = z.template segment<2 * N>(0);
        next.template segment<2 * N>(3 * N + 2) = z.template segment<2 * N>(2 * N);
        stepped = true;
      }
    if (!stepped) {
      using Xp = Vec<T, 2 * N>;
      auto f = [&](int gi, const Xp& xs) {
        const V qs = xs.template segment<N>(0), qds = xs.template segment<N>(N);
        Xp dx;
        const auto& plant = hand.at(g.t[gi]);
        const auto k = nominal.config(qs);
        dx << qds,
            model::acceleration(plant, k, qds, dist.pushed(plant, k, loop.torque(gi - gk), g.t[gi]),
                                dist.at(g.t[gi]));
        return dx;
      };
      Xp xp = y.template segment<2 * N>(0);
      for (int j = 0; j < n_sub; ++j) {
        const int gj = gk + 2 * j;
        xp = rk4_step(f, gj + 1, gj + 2, xp, hs, f(gj, xp));
      }
      next.template segment<2 * N>(0) = xp;
    }
    loop.end_sample(2 * n_sub);
    next(2 * N) = T(k1 + h * rates.k1dot);
    next(2 * N + 1) = T(k2 + h * rates.k2dot);
    next.template segment<N>(2 * N + 2) = V(dh + h * rates.dhatdot);
    const auto ok = L::both(still_alive<T>(alive, next, 2 * N, set.max_abs_state), loop.within());
    if (!L::all(ok)) {
      acc.fail(L::but_not(alive, ok), k);
      alive = ok;
      if (!L::any(alive)) return;
      for (int i = 0; i < S; ++i) y(i) = L::select(alive, next(i), y(i));
    } else {
      y = next;
    }
  }
}

/// The closed loop of sim::rollout, with the reference read from the grid and the trigonometry
/// of q computed once per stage. `truth` has lane parameters P, the design scalar D.
template <class Plant, typename T, typename P, typename D, bool kSubsteps>
void run(const typename Plant::template With<P>& truth, const Plant& nominal,
         const LaneDisturbance<P, Plant::kDof>& dist, const Scenario& sc, const CaseGrid& g,
         const SimSettings& set, const control::Design<D>& d, Accumulator<T, Plant::kDof>& acc) {
  constexpr int N = Plant::kDof;
  using L = Lanes<T>;
  using V = Vec<T, N>;
  using Vd = Vec<double, N>;
  const double h = set.step;
  const int K = set.steps;
  // kSubsteps false: one step per sample, the code the loop had before substeps, so that its
  // FMA contractions (the choice of product to fuse in a Jet's derivatives) and bits stay.
  const int n_sub = kSubsteps ? g.substeps : 1;
  const double hs = kSubsteps ? h / n_sub : h;
  typename L::Mask alive(true);

  V q, qd, dhat;
  for (int i = 0; i < N; ++i) {
    q(i) = T(sc.q0[i]);
    qd(i) = T(sc.qd0[i]);
    dhat(i) = T(sc.dhat0[i]);
  }
  // Ends the run when no lane is left, else keeps the lanes that failed at their last state.
  auto advance = [&](auto& state, const auto& next, int k, int bounded) {
    const auto ok = still_alive<T>(alive, next, bounded, set.max_abs_state);
    if (!L::all(ok)) {
      acc.fail(L::but_not(alive, ok), k);
      alive = ok;
      if (!L::any(alive)) return false;
      for (int i = 0; i < next.size(); ++i) state(i) = L::select(alive, next(i), state(i));
      return true;
    }
    state = next;
    return true;
  };

  const HandPlant<std::decay_t<decltype(truth)>> hand(truth, sc.grasp);
  if (set.mode == Mode::kContinuous) {
    constexpr int S = 3 * N + 2;
    using Z = Vec<T, S>;
    Z z;
    z << q, qd, T(d.k1_0), T(d.k2_0), dhat;
    auto f = [&](int gi, const Z& x, V* u_out = nullptr) {
      const V qx = x.template segment<N>(0), qdx = x.template segment<N>(N);
      const V dhx = x.template segment<N>(2 * N + 2);
      const Vd rdd = grid_at<N>(g.rdd, gi);
      const V e1 = grid_at<N>(g.r, gi).template cast<T>() - qx;
      const V e2 = grid_at<N>(g.rd, gi).template cast<T>() - qdx;
      const auto config = nominal.config(qx);
      const V u =
          control::sl_control(nominal, config, qdx, e1, e2, rdd, x(2 * N), x(2 * N + 1), dhx);
      const auto& plant = hand.at(g.t[gi]);
      const V qdd = model::acceleration(plant, config, qdx, dist.pushed(plant, config, u, g.t[gi]),
                                        dist.at(g.t[gi]));
      const auto rates = control::learning_rates(d, e1, e2, V(rdd.template cast<T>() - qdd));
      if (u_out != nullptr) *u_out = u;
      Z dz;
      dz << qdx, qdd, rates.k1dot, rates.k2dot, rates.dhatdot;
      return dz;
    };
    for (int k = 0;; ++k) {
      V u;
      const int gk = 2 * k * n_sub;
      const Z s1 = f(gk, z, &u);
      const T k1 = z(2 * N), k2 = z(2 * N + 1);
      const V qk = z.template segment<N>(0);
      acc.add(alive, k, qk, V(z.template segment<N>(N)),
              grid_at<N>(g.r, gk).template cast<T>() - qk, u, k1, k2,
              z.template segment<N>(2 * N + 2), control::condition21_margin(d, k1, k2));
      if (k == K) return;
      auto fz = [&](int gi, const Z& zs) { return f(gi, zs); };
      Z next = rk4_step(fz, gk + 1, gk + 2, z, hs, s1);
      if constexpr (kSubsteps)
        for (int j = 1; j < n_sub; ++j)
          next = rk4_step(fz, gk + 2 * j + 1, gk + 2 * j + 2, next, hs, f(gk + 2 * j, next));
      if (!advance(z, next, k, 2 * N)) return;
    }
  }

  // Sampled-data implementation: x = (q, q', k1, k2, d_hat); only (q, q') goes through RK4.
  constexpr int S = 3 * N + 2;
  using X = Vec<T, S>;
  using Xp = Vec<T, 2 * N>;
  X x;
  x << q, qd, T(d.k1_0), T(d.k2_0), dhat;
  if (set.sampled_gain > 0) acc.track_sampled(d, set.sampled_gain);
  V e2_prev = V::Zero();
  for (int k = 0;; ++k) {
    const V qk = x.template segment<N>(0), qdk = x.template segment<N>(N);
    const V dh = x.template segment<N>(2 * N + 2);
    const T k1 = x(2 * N), k2 = x(2 * N + 1);
    const int gk = 2 * k * n_sub;
    const Vd rdd = grid_at<N>(g.rdd, gk);
    const V e1 = grid_at<N>(g.r, gk).template cast<T>() - qk;
    const V e2 = grid_at<N>(g.rd, gk).template cast<T>() - qdk;
    const V e2dot = k == 0 ? V::Zero().eval() : ((e2 - e2_prev) / h).eval();
    const auto config = nominal.config(qk);
    const V u = control::sl_control(nominal, config, qdk, e1, e2, rdd, k1, k2, dh);
    acc.add(alive, k, qk, qdk, e1, u, k1, k2, dh, control::condition21_margin(d, k1, k2));
    if (k == K) return;
    const auto rates = control::learning_rates(d, e1, e2, e2dot);
    e2_prev = e2;
    auto f = [&](int gi, const Xp& xs) {
      const V qs = xs.template segment<N>(0), qds = xs.template segment<N>(N);
      Xp dx;
      const auto& plant = hand.at(g.t[gi]);
      const auto k = nominal.config(qs);
      dx << qds,
          model::acceleration(plant, k, qds, dist.pushed(plant, k, u, g.t[gi]), dist.at(g.t[gi]));
      return dx;
    };
    Xp xp = x.template segment<2 * N>(0), s1;
    const auto& plant = hand.at(g.t[gk]);
    s1 << qdk, model::acceleration(plant, config, qdk, dist.pushed(plant, config, u, g.t[gk]),
                                   dist.at(g.t[gk]));
    if constexpr (kSubsteps)
      for (int j = 1; j < n_sub; ++j) {  // all but the last substep
        xp = rk4_step(f, gk + 2 * j - 1, gk + 2 * j, xp, hs, s1);
        s1 = f(gk + 2 * j, xp);
      }
    const int last = gk + 2 * (n_sub - 1);
    X next;
    next << rk4_step(f, last + 1, last + 2, xp, hs, s1), T(k1 + h * rates.k1dot),
        T(k2 + h * rates.k2dot), V(dh + h * rates.dhatdot);
    if (!advance(x, next, k, 2 * N)) return;
  }
}

/// run, flattened (everything it calls inlined) so that the compiler sees a whole RK4 stage:
/// what does not depend on the state (the plant's constant inertia terms, their pivots) leaves
/// the chain of dependent operations each stage waits on. For the closed-form plants; a URDF
/// tree's recursions are too large for it (GCC 12 fails on them) and gain less.
template <class Plant, typename T, typename P, typename D, bool kSubsteps>
__attribute__((flatten)) void run_flat(const typename Plant::template With<P>& truth,
                                       const Plant& nominal,
                                       const LaneDisturbance<P, Plant::kDof>& dist,
                                       const Scenario& sc, const CaseGrid& g,
                                       const SimSettings& set, const control::Design<D>& d,
                                       Accumulator<T, Plant::kDof>& acc) {
  run<Plant, T, P, D, kSubsteps>(truth, nominal, dist, sc, g, set, d, acc);
}

template <class Plant, typename T, typename P, typename D>
void run_closed_loop(const typename Plant::template With<P>& truth, const Plant& nominal,
                     const LaneDisturbance<P, Plant::kDof>& dist, const Scenario& sc,
                     const CaseGrid& g, const SimSettings& set, const control::Design<D>& d,
                     Accumulator<T, Plant::kDof>& acc, const std::uint64_t* keys) {
  if (set.bandwidth > 0) acc.track_bandwidth(d, set.bandwidth);
  if (set.mode == Mode::kSampled && set.loop.active())
    return run_loop<Plant, T, P, D>(truth, nominal, dist, sc, g, set, d, acc, keys);
  auto go = [&]<bool kSubsteps>() {
    if constexpr (Plant::kName == "urdf")
      run<Plant, T, P, D, kSubsteps>(truth, nominal, dist, sc, g, set, d, acc);
    else
      run_flat<Plant, T, P, D, kSubsteps>(truth, nominal, dist, sc, g, set, d, acc);
  };
  if (g.substeps == 1)
    go.template operator()<false>();
  else
    go.template operator()<true>();
}

template <int N>
void check_same_case(const Scenario* const* sc, int lanes) {
  const auto& p0 = sc[0]->disturbance.pulses;
  for (int l = 1; l < lanes; ++l) {
    const auto& p = sc[l]->disturbance.pulses;
    SLTUNE_DEMAND(p.size() == p0.size() && sc[l]->q0 == sc[0]->q0 && sc[l]->qd0 == sc[0]->qd0 &&
                  sc[l]->disturbance.pushes.size() == sc[0]->disturbance.pushes.size() &&
                  sc[l]->grasp.from == sc[0]->grasp.from && sc[l]->grasp.to == sc[0]->grasp.to);
    for (size_t j = 0; j < p.size(); ++j)
      SLTUNE_DEMAND(p[j].coord == p0[j].coord && p[j].t0 == p0[j].t0 && p[j].t1 == p0[j].t1);
  }
}

}  // namespace

namespace {

/// What a run's plant can compute once (URDF plants: their inertias), computed.
template <class Plant>
void freeze(Plant& plant) {
  if constexpr (requires { plant.freeze(); }) plant.freeze();
}
template <class Plant>
Plant frozen(const Plant& plant) {
  Plant out = plant;
  freeze(out);
  return out;
}

/// Runs `lanes` plants in the lanes of B (see rollout_batch).
template <class B, class Plant>
void run_lanes(const Plant* const* truths, const Scenario* const* scenarios, int lanes,
               const Plant& nominal, const CaseGrid& grid, const SimSettings& set,
               const control::Design<double>& design, bool pulse, RolloutResult<double>* out,
               double* windows, int window) {
  constexpr int N = Plant::kDof, W = Lanes<B>::kWidth;
  SLTUNE_DEMAND(lanes >= 1 && lanes <= W && grid.dof == N);
  check_same_case<N>(scenarios, lanes);
  // Lanes past `lanes` repeat the last plant: the same code runs however full the batch is.
  auto gather = [&](auto&& value) {
    alignas(64) double v[W];
    for (int l = 0; l < W; ++l) v[l] = value(std::min(l, lanes - 1));
    return B::load_aligned(v);
  };
  auto truth = nominal.template with<B>();
  for (size_t j = 0; j < truth.p.size(); ++j)
    truth.p[j] = gather([&](int l) { return truths[l]->p[j]; });
  freeze(truth);
  const LaneDisturbance<B, N> dist(scenarios, gather);
  const int per_lane = windows != nullptr ? num_windows(set, window) * 2 * N : 0;
  std::vector<B> lane_windows(per_lane);
  Accumulator<B, N> acc(set, *scenarios[0], pulse,
                        windows != nullptr ? lane_windows.data() : nullptr, window);
  std::uint64_t keys[W];
  for (int l = 0; l < W; ++l) keys[l] = plant_key(truths[std::min(l, lanes - 1)]->p);
  run_closed_loop<Plant, B, B, double>(truth, frozen(nominal), dist, *scenarios[0], grid, set,
                                       design, acc, keys);
  for (int l = 0; l < lanes; ++l) {
    out[l] = acc.result(l);
    for (int i = 0; i < per_lane; ++i) windows[l * per_lane + i] = lane_windows[i].get(l);
  }
}

}  // namespace

template <class Plant>
void rollout_batch(const Plant* const* truths, const Scenario* const* scenarios, int lanes,
                   const Plant& nominal, const CaseGrid& grid, const SimSettings& set,
                   const control::Design<double>& design, bool pulse, RolloutResult<double>* out,
                   double* windows, int window) {
  run_lanes<Batch>(truths, scenarios, lanes, nominal, grid, set, design, pulse, out, windows,
                   window);
}

template <class Plant, typename T>
RolloutResult<T> rollout_fast(const Plant& truth, const Plant& nominal, const Scenario& sc,
                              const CaseGrid& grid, const SimSettings& set,
                              const control::Design<T>& design, bool pulse, T* windows,
                              int window) {
  constexpr int N = Plant::kDof;
  SLTUNE_DEMAND(grid.dof == N);
  if constexpr (std::is_same_v<T, double>) {
    const Plant* truths[] = {&truth};
    const Scenario* scenarios[] = {&sc};
    RolloutResult<double> out;
    run_lanes<Narrow>(truths, scenarios, 1, nominal, grid, set, design, pulse, &out, windows,
                      window);
    return out;
  } else {
    const Scenario* scenarios[] = {&sc};
    const LaneDisturbance<double, N> dist(scenarios, [](auto&& value) { return value(0); });
    Accumulator<T, N> acc(set, sc, pulse, windows, window);
    const std::uint64_t key = plant_key(truth.p);
    run_closed_loop<Plant, T, double, T>(frozen(truth), frozen(nominal), dist, sc, grid, set,
                                         design, acc, &key);
    return acc.result(0);
  }
}

}  // namespace sltune::sim

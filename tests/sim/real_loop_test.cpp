// The real arm's loop (sim::RealLoop) checked against what holds whatever the implementation:
// the delayed loop's stability limit from its own state map, the elastic joint's frequency from
// the two-mass formula, the noise-driven variance from the discrete Lyapunov equation, the rate
// limit and the lag from their definitions, and the fast path against the reference rollout.
#include "sltune/sim/real_loop.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <random>

#include "../../src/sim/rollout_stats.hpp"
#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/substeps.hpp"

namespace {

using namespace sltune;
namespace fs = std::filesystem;

// One revolute joint about the vertical (no gravity torque), a link of inertia `izz` about it
// and no friction: with the exact model, the controller's error dynamics are exactly
// e'' = -k1 e - k2 e' + (d_hat - d).
std::string OneJointUrdf(double izz) {
  return R"(<robot name="one">
  <link name="base"/>
  <joint name="j" type="continuous">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
  </joint>
  <link name="arm">
    <inertial><mass value="1"/>
      <inertia ixx="1" iyy="1" izz=")" +
         std::to_string(izz) + R"(" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>
)";
}

// A problem of the one joint: `extra` adds sections (timing, sensing, drive) and `plant` keys.
sim::Problem OneJoint(const std::string& extra, const std::string& plant = "", double h = 0.01,
                      double horizon = 200, double izz = 0.5) {
  const fs::path dir = fs::temp_directory_path() / "sltune_real_loop_test";
  fs::create_directories(dir);
  test::WriteFile(dir / "one.urdf", OneJointUrdf(izz));
  const std::string text =
      "name: one\n"
      "plant: {model: urdf, file: " +
      (dir / "one.urdf").string() + plant +
      "}\n"
      "simulation: {step: " +
      std::to_string(h) + ", horizon: " + std::to_string(horizon) +
      ", mode: sampled, settling_time: " + std::to_string(horizon / 2) + "}\n" + extra +
      "cases:\n"
      "  - name: c\n"
      "    initial: {q: {j: 0.1}}\n"
      "    reference: {j: {constant: 0}}\n"
      "    gains: {k1d: 1, k2d: 1, alpha1: 0, alpha2: 0, alpha_d: 0, k1_0: 1, k2_0: 1}\n";
  return io::load_problem_text(text, (dir / "one.yaml").string());
}

control::Design<double> FixedGains(double k1, double k2) {
  control::Design<double> d;
  d.k1d = d.k1_0 = k1;
  d.k2d = d.k2_0 = k2;
  d.alpha1 = d.alpha2 = d.alpha_d = 0;
  return d;
}

// The loop of (e, e') with its torque `delay` samples late, written from its update equations:
// the command a_k = -k1 e_k - k2 e'_k, applied over sample k as w_k = a_{k-delay} under a
// zero-order hold; the state (e, e', a_{k-1}, ..., a_{k-delay}).
double DelayedRadius(double k1, double k2, double h, int delay) {
  const int n = 2 + delay;
  Eigen::MatrixXd A(n, n);
  for (int j = 0; j < n; ++j) {
    const Eigen::VectorXd x = Eigen::VectorXd::Unit(n, j);
    const double a = -k1 * x(0) - k2 * x(1);
    const double w = delay == 0 ? a : x(1 + delay);
    Eigen::VectorXd y(n);
    y(0) = x(0) + h * x(1) + 0.5 * h * h * w;
    y(1) = x(1) + h * w;
    for (int i = 0; i < delay; ++i) y(2 + i) = i == 0 ? a : x(1 + i);
    A.col(j) = y;
  }
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

// The largest k2 (k1 fixed) at which that loop is stable: bisection on its spectral radius.
double LargestStableK2(double k1, double h, int delay) {
  double lo = 2 * std::sqrt(k1), hi = 3 / h;
  EXPECT_LT(DelayedRadius(k1, lo, h, delay), 1);
  EXPECT_GT(DelayedRadius(k1, hi, h, delay), 1);
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (DelayedRadius(k1, mid, h, delay) < 1 ? lo : hi) = mid;
  }
  return lo;
}

TEST(RealLoop, DelayMovesTheStabilityLimitToTheDelayedLoopsRoot) {
  const double h = 0.01, k1 = 100;
  double previous = INFINITY;
  for (int delay : {0, 1, 2}) {
    SCOPED_TRACE("delay " + std::to_string(delay));
    const sim::Problem p = OneJoint("timing: {delay: " + std::to_string(delay) + "}\n");
    const double limit = LargestStableK2(k1, h, delay);
    EXPECT_LT(limit, previous);  // each sample of delay lowers it
    previous = limit;
    const auto inside =
        sim::simulate(p, p.cases[0], FixedGains(k1, 0.97 * limit), sim::Mode::kSampled);
    EXPECT_FALSE(inside.diverged);
    EXPECT_LT(std::abs(inside.final_error(0)), 1e-8);
    const auto past =
        sim::simulate(p, p.cases[0], FixedGains(k1, 1.03 * limit), sim::Mode::kSampled);
    EXPECT_TRUE(past.diverged);
    // The sampled loop's margin (the tuner's constraint) names the same limit at gain 1.
    sim::Problem q = p;
    q.settings.sampled_gain = 1;
    EXPECT_GT(
        value_of(sim::simulate(q, q.cases[0], FixedGains(k1, 0.97 * limit), sim::Mode::kSampled)
                     .sampled_margin_min),
        0);
    EXPECT_LT(
        value_of(sim::simulate(q, q.cases[0], FixedGains(k1, 1.03 * limit), sim::Mode::kSampled)
                     .sampled_margin_min),
        0);
  }
}

// The whole loop with d_hat's learning and a gain margin G, N samples late: state (e, e', d_hat -
// d, w_{k-1}, a_{k-1} ... a_{k-N}), a_k = -G (k1 e + k2 e') + (d_hat - d), w_k = a_{k-N}, d_hat by
// an Euler step of (14) with e2' by backward difference (w_{k-1}).
double FullDelayedRadius(const control::Design<double>& d, double k1, double k2, double h, double G,
                         int delay) {
  const int n = 4 + delay;
  Eigen::MatrixXd A(n, n);
  for (int j = 0; j < n; ++j) {
    const Eigen::VectorXd x = Eigen::VectorXd::Unit(n, j);
    const double a = -G * (k1 * x(0) + k2 * x(1)) + x(2);
    const double w = delay == 0 ? a : x(3 + delay);
    Eigen::VectorXd y(n);
    y(0) = x(0) + h * x(1) + 0.5 * h * h * w;
    y(1) = x(1) + h * w;
    y(2) = x(2) - G * h * d.alpha_d * (x(3) + d.k2d * x(1) + d.k1d * x(0));
    y(3) = w;
    for (int i = 0; i < delay; ++i) y(4 + i) = i == 0 ? a : x(3 + i);
    A.col(j) = y;
  }
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

TEST(RealLoop, DelayedMarginIsPositiveExactlyWhenTheLoopIsStable) {
  std::mt19937_64 rng(11);
  auto log_uniform = [&](double lo, double hi) {
    return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
  };
  int stable = 0, unstable = 0;
  for (int i = 0; i < 20000; ++i) {
    const int delay = 1 + i % 4;
    const double h = log_uniform(1e-3, 0.05);
    control::Design<double> d;
    d.k1d = log_uniform(0.1, 1e4);
    d.k2d = log_uniform(0.1, 300);
    d.alpha_d = log_uniform(1e-3, 1 / h);
    const double k2 = log_uniform(0.01, 1.5 / h), k1 = log_uniform(0.01, 3 / (h * h));
    const double G = log_uniform(1, 3);
    const double rho = FullDelayedRadius(d, k1, k2, h, G, delay);
    if (std::abs(rho - 1) < 1e-6) continue;
    const double m = sim::schur_margin(
        control::delayed_loop(d.alpha_d, d.k1d, d.k2d, k1, k2, h, G, delay, true));
    EXPECT_EQ(m > 0, rho < 1) << "delay " << delay << " h " << h << " k1 " << k1 << " k2 " << k2
                              << " alpha_d " << d.alpha_d << ": margin " << m << ", radius " << rho;
    EXPECT_LE(m, 1);
    (rho < 1 ? stable : unstable) += 1;
  }
  EXPECT_GT(stable, 2000);
  EXPECT_GT(unstable, 2000);
}

// A free two-mass system (no damping, no control: zero gains on a frictionless horizontal joint
// give u = 0): after a short push, link and motor swing against each other at
// sqrt(K (1/J_l + 1/J_m)); the link's angle is that oscillation on a uniform drift, which its
// second difference removes.
TEST(RealLoop, ElasticJointSwingsAtTheTwoMassFrequency) {
  const double Jl = 0.5, Jm = 0.2, K = 400, h = 1e-3;
  const double omega = std::sqrt(K * (1 / Jl + 1 / Jm));
  const sim::Problem p =
      OneJoint("disturbance: {pulses: [{coord: j, magnitude: 1, from: 0, to: 0.005}]}\n",
               ", elastic: {stiffness: " + std::to_string(K) +
                   "}, nominal: {joints.j.armature: " + std::to_string(Jm) + "}",
               h, 3, Jl);
  sim::Trace trace(1, p.settings.steps + 1);
  const auto r = sim::simulate(p, p.cases[0], FixedGains(0, 0), sim::Mode::kSampled, &trace);
  ASSERT_FALSE(r.diverged);
  std::vector<double> dd, t;
  for (int k = 10; k + 1 < trace.used; ++k) {
    dd.push_back(trace.rows(k + 1, 1) - 2 * trace.rows(k, 1) + trace.rows(k - 1, 1));
    t.push_back(trace.rows(k, 0));
  }
  std::vector<double> crossings;  // upward zero crossings, by linear interpolation
  for (size_t k = 1; k < dd.size(); ++k)
    if (dd[k - 1] < 0 && dd[k] >= 0)
      crossings.push_back(t[k - 1] + h * dd[k - 1] / (dd[k - 1] - dd[k]));
  ASSERT_GE(crossings.size(), 20u);
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  EXPECT_NEAR(2 * M_PI / period, omega, 1e-6 * omega);
}

// As the spring stiffens the elastic arm tends to the rigid one (link and motor inertia summed).
TEST(RealLoop, StiffSpringsTendToTheRigidArm) {
  const sim::Problem rigid = OneJoint("", ", nominal: {joints.j.armature: 0.2}", 0.01, 5);
  const auto d = FixedGains(25, 10);
  const auto base = sim::simulate(rigid, rigid.cases[0], d, sim::Mode::kSampled);
  double previous = INFINITY;
  for (double K : {1e3, 1e4, 1e5, 1e6}) {
    const sim::Problem p =
        OneJoint("",
                 ", elastic: {stiffness: " + std::to_string(K) +
                     ", transmission_damping: 1}, nominal: {joints.j.armature: 0.2}",
                 0.01, 5);
    const auto r = sim::simulate(p, p.cases[0], d, sim::Mode::kSampled);
    ASSERT_FALSE(r.diverged) << K;
    const double gap = std::abs(r.whole.ise(0) - base.whole.ise(0));
    EXPECT_LT(gap, 0.5 * previous) << K;
    previous = gap;
  }
  EXPECT_LT(previous, 1e-4 * base.whole.ise(0));
}

// Position fixed at the reference, a velocity read with white noise of std sigma: the closed loop
// x+ = F x + g n (x = (q, q'), gains (k1, k2) fixed) has the stationary covariance P = F P F^T +
// sigma^2 g g^T (iterated here to convergence); the settled mean square of q over 100000 samples
// of the fixed seed agrees within its Monte-Carlo error.
TEST(RealLoop, VelocityNoiseGivesTheLyapunovVariance) {
  const double h = 0.01, k1 = 100, k2 = 14, sigma = 0.05;
  const sim::Problem p = OneJoint(
      "sensing: {velocity: {from: measured, noise: " + std::to_string(sigma) + "}, seed: 3}\n", "",
      h, 2010);
  const auto r = sim::simulate(p, p.cases[0], FixedGains(k1, k2), sim::Mode::kSampled);
  ASSERT_FALSE(r.diverged);
  // q'' = -k1 q - k2 (q' + n) under the hold.
  Eigen::Matrix2d F;
  Eigen::Vector2d b(0.5 * h * h, h), g = -k2 * b;
  F << 1 - 0.5 * h * h * k1, h - 0.5 * h * h * k2, -h * k1, 1 - h * k2;
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  for (int i = 0; i < 100000; ++i) P = F * P * F.transpose() + sigma * sigma * g * g.transpose();
  const double measured = r.settled.sum_sq(0) / r.settled.samples;
  // The samples are correlated over about 1 / (h zeta omega) = 14 samples: the estimate's
  // relative standard error is about 2 % here (5 seeds of 100000 samples: 0-4 % off); 8 % is
  // four of them.
  EXPECT_NEAR(measured, P(0, 0), 0.08 * P(0, 0));
  EXPECT_GT(P(0, 0), 0);
}

TEST(RealLoop, QuantisedPositionsAreMultiplesOfTheResolution) {
  sim::SimSettings set;
  set.step = 1e-3;
  set.loop.position_resolution = {2 * M_PI / (1 << 19), 1e-4};
  set.loop.position_noise = {0, 3e-4};
  sim::Scenario sc;
  sc.name = "c";
  const std::uint64_t key = 42;
  sim::LoopRun<double, 2> loop(set, sc, 1, &key);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> any(-3, 3);
  for (int k = 0; k < 1000; ++k) {
    const Vec<double, 2> q(any(rng), any(rng)), qd(any(rng), any(rng));
    Vec<double, 2> qm, qdm;
    loop.measure(k, q, qd, qm, qdm);
    for (int i = 0; i < 2; ++i) {
      const double res = set.loop.position_resolution[i];
      EXPECT_EQ(qm(i), res * std::round(qm(i) / res)) << qm(i);
      EXPECT_LE(std::abs(qm(i) - q(i)), i == 0 ? 0.5 * res : 0.5 * res + 6 * 3e-4);
      EXPECT_EQ(qdm(i), qd(i));  // measured and noise-free
    }
  }
}

TEST(RealLoop, RateLimitBoundsEveryStepAndTheLagIsFirstOrder) {
  sim::SimSettings set;
  set.step = 1e-3;
  set.loop.rate_limit = {1000};
  sim::Scenario sc;
  const std::uint64_t key = 0;
  sim::LoopRun<double, 1> limited(set, sc, 1, &key);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> any(-50, 50);
  double last = 0;
  for (int k = 0; k < 2000; ++k) {
    limited.command(Vec<double, 1>(any(rng)));
    const double now = limited.torque(0)(0);
    if (k > 0) {
      EXPECT_LE(std::abs(now - last), 1000 * set.step * (1 + 1e-12));
    }
    last = now;
  }
  // The lag's step response: the torque at every grid point of every sample is 1 - e^(-t/tau).
  set.loop.rate_limit.clear();
  set.loop.lag = 0.002;
  const int substeps = 3;
  sim::LoopRun<double, 1> lag(set, sc, substeps, &key);
  lag.command(Vec<double, 1>(0.0));  // the drive at rest
  lag.end_sample(2 * substeps);
  for (int k = 1; k < 20; ++k) {
    lag.command(Vec<double, 1>(1.0));
    for (int s = 0; s <= 2 * substeps; ++s) {
      const double t = (k - 1) * set.step + s * set.step / substeps / 2;
      EXPECT_NEAR(lag.torque(s)(0), 1 - std::exp(-t / set.loop.lag), 1e-14);
    }
    lag.end_sample(2 * substeps);
  }
}

// Saturation clips what the joint gets, not what the controller asks: the drive's torque stays
// within the limit while the recorded command may exceed it.
TEST(RealLoop, SaturationClipsTheTorque) {
  sim::SimSettings set;
  set.step = 1e-3;
  set.loop.saturation = {5};
  sim::Scenario sc;
  const std::uint64_t key = 0;
  sim::LoopRun<double, 1> loop(set, sc, 1, &key);
  for (double u : {-20.0, -5.0, 0.3, 4.9, 7.0}) {
    loop.command(Vec<double, 1>(u));
    EXPECT_EQ(loop.torque(0)(0), std::clamp(u, -5.0, 5.0));
  }
}

// A command past kRunawayCommand x the drive's clip diverges, in the reference rollout and the
// fast path alike: the one joint's first command u0 (read off an unclipped trace) against a clip
// just under and just over u0 / kRunawayCommand. Just over, the clipped arm creeps and its
// command only falls, so it never runs away.
TEST(RealLoop, ACommandFarPastTheClipDiverges) {
  sim::Trace free_trace(1, 2);
  const sim::Problem free = OneJoint("", "", 0.01, 2);
  sim::simulate(free, free.cases[0], FixedGains(1, 1), sim::Mode::kSampled, &free_trace);
  const double u0 = std::abs(free_trace.rows(0, 4));
  ASSERT_GT(u0, 0);
  using Arm = model::UrdfRobotT<1>;
  for (const double f : {0.99, 1.01}) {
    SCOPED_TRACE(f);
    const double clip = f * u0 / sim::kRunawayCommand;
    char text[64];
    std::snprintf(text, sizeof text, "drive: {saturation: %.17g}\n", clip);
    const sim::Problem p = OneJoint(text, "", 0.01, 2);
    sim::Trace trace(1, p.settings.steps + 1);
    const auto ref = sim::simulate(p, p.cases[0], FixedGains(1, 1), sim::Mode::kSampled, &trace);
    const auto& truth = std::get<Arm>(p.truth);
    sim::SimSettings set = p.settings;
    set.mode = sim::Mode::kSampled;
    set.substeps = sim::substeps(truth, p.cases[0], set, set.mode);
    const sim::CaseGrid grid = sim::make_grid(p.cases[0], set, set.substeps);
    const auto fast =
        sim::rollout_fast(truth, std::get<Arm>(p.nominal), p.cases[0], grid, set, FixedGains(1, 1));
    EXPECT_EQ(ref.diverged, f < 1);
    EXPECT_EQ(fast.diverged, f < 1);
    if (f < 1) {
      EXPECT_EQ(ref.samples, 1);  // the first command already ran away
      EXPECT_EQ(fast.samples, 1);
    } else {
      EXPECT_LT(trace.rows.col(4).head(trace.used).cwiseAbs().maxCoeff(),
                sim::kRunawayCommand * clip);
    }
  }
}

// The fast path (a SIMD batch of Panda arms, and one arm with Jets) computes what the reference
// rollout computes with every effect of the loop on: delay, noisy quantised positions, a
// differenced and filtered velocity, lag, rate limit, saturation and elastic joints.
TEST(RealLoop, FastPathMatchesTheReferenceRolloutWithEveryEffect) {
  tune::TuneProblem p = io::load_tune_problem(test::source_path("problems/panda_robust.yaml"));
  if (!p.sim.settings.loop.elastic) GTEST_SKIP() << "the Panda problem has no elastic joints";
  sim::SimSettings set = p.sim.settings;
  set.steps = 1200;
  set.mode = sim::Mode::kSampled;
  set.sampled_gain = 2;
  set.loop.delay = 1;
  set.loop.position_noise.assign(7, 1e-5);
  set.loop.differenced = true;
  set.loop.velocity_cutoff = 100;
  set.loop.lag = 0.001;
  set.loop.rate_limit.assign(7, 1000);
  using Panda = model::UrdfRobotT<7>;
  const auto plants = eval::validation_plants(p.sim, p.eval.uncertainty);
  const int w = sim::batch_width();
  const Panda* truths[sim::kMaxBatchWidth];
  for (int l = 0; l < w; ++l) truths[l] = &std::get<Panda>(plants[l].plant);
  const auto& nominal = std::get<Panda>(p.sim.nominal);
  const sim::Scenario& c = p.sim.cases[0];
  int n_sub = 1;  // the batch's: what its stiffest arm needs (as the Evaluator takes it)
  for (int l = 0; l < w; ++l) n_sub = std::max(n_sub, sim::substeps(*truths[l], c, set, set.mode));
  sim::SimSettings fixed = set;
  fixed.substeps = n_sub;
  const sim::CaseGrid grid = sim::make_grid(c, fixed, n_sub);
  const sim::Scenario* scenarios[sim::kMaxBatchWidth];
  for (int l = 0; l < w; ++l) scenarios[l] = &c;
  sim::RolloutResult<double> out[sim::kMaxBatchWidth];
  sim::rollout_batch(truths, scenarios, w, nominal, grid, fixed, c.design, false, out);
  for (int l = 0; l < w; ++l) {
    const auto oracle = sim::rollout(*truths[l], nominal, c, fixed, c.design);
    ASSERT_FALSE(oracle.diverged) << l;
    ASSERT_FALSE(out[l].diverged) << l;
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(out[l].whole.ise(i), oracle.whole.ise(i), 1e-9 * oracle.whole.ise(i)) << l;
      EXPECT_NEAR(out[l].peak_u(i), oracle.peak_u(i), 1e-9 * oracle.peak_u(i)) << l;
      EXPECT_NEAR(out[l].peak_qd(i), oracle.peak_qd(i), 1e-9 * oracle.peak_qd(i)) << l;
    }
    EXPECT_NEAR(out[l].sampled_margin_min, oracle.sampled_margin_min, 1e-9);
  }
  control::Design<sim::Jet8> dj = c.design.cast<sim::Jet8>();
  for (int i = 0; i < control::Design<double>::kSize; ++i) dj[i].v[i] = 1;
  const auto fast = sim::rollout_fast(*truths[0], nominal, c, grid, fixed, dj);
  const auto ref = sim::rollout(*truths[0], nominal, c, fixed, dj);
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(fast.whole.ise(i).a, ref.whole.ise(i).a, 1e-9 * ref.whole.ise(i).a);
    for (int j = 0; j < 7; ++j)
      EXPECT_NEAR(fast.whole.ise(i).v[j], ref.whole.ise(i).v[j],
                  1e-6 * std::abs(ref.whole.ise(i).v[j]) + 1e-14);
  }
}

// Elastic joints are refused in one line where the file cannot say them.
TEST(RealLoop, ElasticJointRefusals) {
  auto message = [](const std::string& plant) {
    try {
      OneJoint("", plant);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  const auto has = [&](const std::string& plant, const std::string& phrase) {
    const std::string m = message(plant);
    EXPECT_NE(m.find(phrase), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  };
  has(", elastic: {stiffness: 100}", "'j' has no motor inertia (joints.j.armature is 0)");
  has(", elastic: {stiffness: 0}, nominal: {joints.j.armature: 0.1}", "expected a stiffness > 0");
  has(", elastic: {transmission_damping: 1}, nominal: {joints.j.armature: 0.1}",
      "missing key 'stiffness'");
  has(", elastic: {stiffness: {k: 1}}, nominal: {joints.j.armature: 0.1}", "unknown");
  has(", elastic: {stiffness: 100, damping: 1}, nominal: {joints.j.armature: 0.1}",
      "transmission_damping");
  // Loaded, the parameters are the plant's, named as the uncertainty names them.
  const sim::Problem p = OneJoint("",
                                  ", elastic: {stiffness: 100, transmission_damping: 2}, "
                                  "nominal: {joints.j.armature: 0.1}");
  EXPECT_TRUE(p.settings.loop.elastic);
  const auto& truth = std::get<model::UrdfRobotT<1>>(p.truth);
  EXPECT_EQ(truth.stiffness(0), 100);
  EXPECT_EQ(truth.transmission_damping(0), 2);
  EXPECT_EQ(truth.armature(0), 0.1);
  EXPECT_EQ(truth.params()[truth.model->elastic_index()].name, "joints.j.stiffness");
}

}  // namespace

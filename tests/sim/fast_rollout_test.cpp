// The fast rollout against the reference rollout (the oracle) on every case and mode of the
// paper's problem and of mismatched plants, diverging ones included; the batch against the
// single-plant path, lane by lane; lane independence (a plant's result does not depend on the
// batch it is in, bitwise); the pulse metrics against the trace; and no allocation in the loop.
#include "sltune/sim/fast_rollout.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "../alloc_count.hpp"
#include "../test_util.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/sim/problem.hpp"
#include "wrist.hpp"

namespace {

using namespace sltune;

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// |a - b| <= tol * max(|a|, |b|, floor): relative, with an absolute floor for values near 0.
void ExpectClose(double a, double b, double tol, const std::string& what, double floor = 1e-300) {
  EXPECT_LE(std::abs(a - b), tol * std::max({std::abs(a), std::abs(b), floor}))
      << what << ": " << a << " vs " << b;
}

// Every statistic of two results of the same run; `tol` 0 asks for the same bits.
template <typename T>
void ExpectSameRun(const sim::RolloutResult<T>& a, const sim::RolloutResult<T>& b, double tol,
                   const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.diverged, b.diverged);
  ASSERT_EQ(a.samples, b.samples);
  if (a.diverged) {
    EXPECT_TRUE(SameBits(a.t_fail, b.t_fail));
  }
  auto check = [&](const T& x, const T& y, const char* name, double floor) {
    const double xv = value_of(x), yv = value_of(y);
    if (tol == 0) {
      EXPECT_TRUE(SameBits(xv, yv)) << name << ": " << xv << " vs " << yv;
    } else {
      ExpectClose(xv, yv, tol, name, floor);
    }
    if constexpr (!std::is_same_v<T, double>)
      for (int k = 0; k < x.v.size(); ++k)
        ExpectClose(x.v[k], y.v[k], tol == 0 ? 1e-15 : tol, std::string(name) + " derivative",
                    1e-3 * floor);
  };
  auto vec = [&](const VecX<T>& x, const VecX<T>& y, const char* name, double floor) {
    ASSERT_EQ(x.size(), y.size()) << name;
    for (int i = 0; i < x.size(); ++i) check(x(i), y(i), name, floor);
  };
  // An error e = r - q is the difference of O(1) numbers, so its rounding is relative to 1, and
  // that of a settled e^2 integral to the size of the reference (floors).
  vec(a.whole.ise, b.whole.ise, "ise", 1e-6);
  vec(a.whole.sum_sq, b.whole.sum_sq, "sum_sq", 1e-6);
  vec(a.whole.max_abs, b.whole.max_abs, "max_abs", 1);
  vec(a.settled.ise, b.settled.ise, "settled ise", 1e-6);
  vec(a.settled.max_abs, b.settled.max_abs, "settled max_abs", 1);
  vec(a.peak_u, b.peak_u, "peak_u", 1);
  vec(a.effort, b.effort, "effort", 1e-6);
  vec(a.final_error, b.final_error, "final_error", 1);
  vec(a.final_dhat, b.final_dhat, "final_dhat", 1);
  check(a.final_k1, b.final_k1, "final_k1", 1);
  check(a.final_k2, b.final_k2, "final_k2", 1);
  check(a.margin_min, b.margin_min, "margin_min", 1);
  ASSERT_EQ(std::isinf(value_of(a.sampled_margin_min)), std::isinf(value_of(b.sampled_margin_min)));
  if (!std::isinf(value_of(a.sampled_margin_min)))
    check(a.sampled_margin_min, b.sampled_margin_min, "sampled_margin_min", 1);
  ExpectClose(a.pulse_peak, b.pulse_peak, tol, "pulse_peak", 1);
  EXPECT_EQ(std::isinf(a.recovery), std::isinf(b.recovery));
  if (!std::isinf(a.recovery)) {
    EXPECT_NEAR(a.recovery, b.recovery, 1e-9) << "recovery";
  }
}

const tune::TuneProblem& Robust() {
  static const tune::TuneProblem p =
      io::load_tune_problem(test::source_path("problems/ppr_robust.yaml"));
  return p;
}

// The paper's own plant and some mismatched ones: the 32 corners of the +-40 % box (on some of
// which the paper's gains diverge) and interior Sobol points, with disturbance scales.
std::vector<eval::PlantSample> Plants() {
  const auto& p = Robust();
  eval::Uncertainty u = p.eval.uncertainty;
  u.disturbance_lo = 0.7;
  u.disturbance_hi = 1.3;
  u.training = {{eval::Sampling::kCorners, 0, 1, true}, {eval::Sampling::kSobol, 11, 3, true}};
  return eval::training_plants(p.sim, u);
}

sim::Scenario Scaled(const sim::Scenario& sc, double scale) {
  sim::Scenario s = sc;
  s.disturbance.scale(scale);
  return s;
}

// The scalar fast path computes what the oracle computes: the same operations but for sin and
// cos (xsimd's polynomial against libm's, each within an ulp or so) and the contraction of
// a*b+c into FMAs in inlined code. Those last-bit differences accumulate over 2800 stages: the
// run-wide statistics and end states agree to 1e-11 relative (most to 1e-13).
constexpr double kTol = 1e-11;
TEST(FastRollout, MatchesTheReferenceRolloutOnEveryCaseModeAndPlant) {
  const auto& p = Robust();
  int diverged = 0, runs = 0;
  for (const auto& c : p.sim.cases) {
    const sim::CaseGrid grid = sim::make_grid(c, p.sim.settings);
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      sim::SimSettings set = p.sim.settings;
      set.mode = mode;
      set.sampled_gain = 2;  // measured in the sampled reading only
      for (const auto& plant : Plants()) {
        const auto& truth = std::get<model::PprRobot>(plant.plant);
        const auto& nominal = std::get<model::PprRobot>(p.sim.nominal);
        const sim::Scenario sc = Scaled(c, plant.disturbance_scale);
        const auto oracle = sim::rollout(truth, nominal, sc, set, c.design);
        const auto fast = sim::rollout_fast(truth, nominal, sc, grid, set, c.design, true);
        // A diverging run amplifies the last-bit differences of sin/cos on its way out.
        ExpectSameRun(fast, oracle, oracle.diverged ? 1e-6 : kTol,
                      c.name + " " + std::string(sim::to_string(mode)) + " " + plant.label);
        diverged += oracle.diverged;
        ++runs;
      }
    }
  }
  EXPECT_GT(diverged, 0) << "no diverging run: the divergence path is untested";
  EXPECT_LT(diverged, runs);
}

// The Panda at 1 kHz (7 joints, Gaz et al.'s sigmoid friction, motor inertia, a payload): the
// batch of its validation arms, each lane another arm with the inertias computed once per
// rollout, against the reference rollout of each arm alone, which recomputes them at every
// stage. Both cases, 1.5 s of each, both readings.
TEST(FastRollout, PandaBatchMatchesTheReferenceRolloutOfEveryArm) {
  const tune::TuneProblem p =
      io::load_tune_problem(test::source_path("problems/panda_robust.yaml"));
  using Panda = model::UrdfRobotT<7>;
  const auto plants = eval::validation_plants(p.sim, p.eval.uncertainty);
  const int w = sim::batch_width();
  ASSERT_GE(static_cast<int>(plants.size()), w);
  const Panda* truths[sim::kMaxBatchWidth];
  for (int l = 0; l < w; ++l) truths[l] = &std::get<Panda>(plants[l].plant);
  const auto& nominal = std::get<Panda>(p.sim.nominal);
  for (const auto& c : p.sim.cases)
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      sim::SimSettings set = p.sim.settings;
      set.steps = 1500;
      set.mode = mode;
      set.sampled_gain = 2;
      set.loop = {};  // the ideal loop's path (the real one's: RealLoop.FastPathMatches...)
      const sim::CaseGrid grid = sim::make_grid(c, set);
      const sim::Scenario* scenarios[sim::kMaxBatchWidth];
      for (int l = 0; l < w; ++l) scenarios[l] = &c;
      sim::RolloutResult<double> out[sim::kMaxBatchWidth];
      sim::rollout_batch(truths, scenarios, w, nominal, grid, set, c.design, true, out);
      for (int l = 0; l < w; ++l) {
        const auto oracle = sim::rollout(*truths[l], nominal, c, set, c.design);
        ASSERT_FALSE(oracle.diverged);
        ExpectSameRun(out[l], oracle, kTol,
                      c.name + " " + std::string(sim::to_string(mode)) + " " + plants[l].label);
      }
    }
}

// With Jets both paths run the same operations (libm's sin and cos for the value, the same
// grid times) but for FMA contraction, so values and derivatives agree to rounding.
TEST(FastRollout, JetMatchesTheReferenceJetRollout) {
  const auto& p = Robust();
  const auto& nominal = std::get<model::PprRobot>(p.sim.nominal);
  const auto& truth = std::get<model::PprRobot>(p.sim.truth);
  for (const auto& c : p.sim.cases) {
    const sim::CaseGrid grid = sim::make_grid(c, p.sim.settings);
    control::Design<sim::Jet8> d = c.design.cast<sim::Jet8>();
    for (int k = 0; k < 7; ++k) d[k].v[k] = 1.0;
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      sim::SimSettings set = p.sim.settings;
      set.mode = mode;
      set.sampled_gain = 2;  // measured in the sampled reading only
      const auto oracle = sim::rollout(truth, nominal, c, set, d);
      const auto fast = sim::rollout_fast(truth, nominal, c, grid, set, d, true);
      ExpectSameRun(fast, oracle, oracle.diverged ? 1e-9 : kTol,
                    c.name + " " + std::string(sim::to_string(mode)));
    }
  }
}

// Jet4 carries the first four design derivatives of Jet8, nothing else differs.
TEST(FastRollout, FourLaneJetCarriesTheSameDerivatives) {
  const auto& p = Robust();
  const auto& c = p.sim.cases[1];
  const sim::CaseGrid grid = sim::make_grid(c, p.sim.settings);
  control::Design<sim::Jet8> d8 = c.design.cast<sim::Jet8>();
  control::Design<sim::Jet4> d4 = c.design.cast<sim::Jet4>();
  const int free[] = {1, 3, 4, 6};
  for (int j = 0; j < 4; ++j) d8[free[j]].v[j] = d4[free[j]].v[j] = 1.0;
  const auto& nominal = std::get<model::PprRobot>(p.sim.nominal);
  const auto& truth = std::get<model::PprRobot>(p.sim.truth);
  const auto r8 = sim::rollout_fast(truth, nominal, c, grid, p.sim.settings, d8);
  const auto r4 = sim::rollout_fast(truth, nominal, c, grid, p.sim.settings, d4);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(SameBits(r8.whole.ise(i).a, r4.whole.ise(i).a));
    for (int j = 0; j < 4; ++j)
      ExpectClose(r8.whole.ise(i).v[j], r4.whole.ise(i).v[j], 1e-15, "d ise / d design");
    for (int j = 4; j < 8; ++j) EXPECT_EQ(r8.whole.ise(i).v[j], 0.0);
  }
}

// Each lane of a batch is the plant run on its own (same xsimd trigonometry, other vector
// width), and a plant's result is bitwise the same whatever batch it is in and however full.
TEST(FastRollout, BatchLanesAreIndependentPlants) {
  const auto& p = Robust();
  const auto plants = Plants();
  const int W = sim::batch_width();
  ASSERT_GE(W, 2);
  ASSERT_LE(W, sim::kMaxBatchWidth);
  const auto& nominal = std::get<model::PprRobot>(p.sim.nominal);
  for (const auto& c : p.sim.cases) {
    const sim::CaseGrid grid = sim::make_grid(c, p.sim.settings);
    std::vector<sim::Scenario> scaled;
    for (const auto& plant : plants) scaled.push_back(Scaled(c, plant.disturbance_scale));
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      sim::SimSettings set = p.sim.settings;
      set.mode = mode;
      set.sampled_gain = 2;  // measured in the sampled reading only
      const std::string what = c.name + " " + std::string(sim::to_string(mode));
      // Batches of W consecutive plants, the last one partly filled.
      std::vector<sim::RolloutResult<double>> batched(plants.size());
      for (size_t first = 0; first < plants.size(); first += W) {
        const int lanes = std::min<int>(W, static_cast<int>(plants.size() - first));
        const model::PprRobot* truths[sim::kMaxBatchWidth];
        const sim::Scenario* scs[sim::kMaxBatchWidth];
        for (int l = 0; l < lanes; ++l) {
          truths[l] = &std::get<model::PprRobot>(plants[first + l].plant);
          scs[l] = &scaled[first + l];
        }
        sim::rollout_batch(truths, scs, lanes, nominal, grid, set, c.design, true,
                           batched.data() + first);
      }
      for (size_t i = 0; i < plants.size(); ++i) {
        const auto& truth = std::get<model::PprRobot>(plants[i].plant);
        // Alone in a batch of one lane: the same bits.
        sim::RolloutResult<double> alone;
        const model::PprRobot* t1[] = {&truth};
        const sim::Scenario* s1[] = {&scaled[i]};
        sim::rollout_batch(t1, s1, 1, nominal, grid, set, c.design, true, &alone);
        ExpectSameRun(batched[i], alone, 0, what + " alone " + plants[i].label);
        const auto single = sim::rollout_fast(truth, nominal, scaled[i], grid, set, c.design, true);
        ExpectSameRun(batched[i], single, batched[i].diverged ? 1e-6 : kTol,
                      what + " scalar " + plants[i].label);
      }
    }
  }
}

// The pulse metrics, recomputed here from the reference rollout's trace by their definition.
TEST(FastRollout, PulseMetricsFollowTheirDefinitionOnTheTrace) {
  const auto& p = Robust();
  const sim::Scenario& sc = p.sim.cases[p.sim.find_case("case_III")];
  ASSERT_EQ(sc.disturbance.pulses.size(), 1u);
  const sim::Pulse pulse = sc.disturbance.pulses[0];
  const double h = p.sim.settings.step;
  int recovered = 0;
  for (const auto& plant : Plants()) {
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      sim::SimSettings set = p.sim.settings;
      set.mode = mode;
      set.sampled_gain = 2;  // measured in the sampled reading only
      sim::Trace trace(3, set.steps + 1);
      const auto& truth = std::get<model::PprRobot>(plant.plant);
      const auto r = sim::rollout(truth, std::get<model::PprRobot>(p.sim.nominal), sc, set,
                                  sc.design, &trace);
      if (r.diverged) continue;
      const int i = pulse.coord;
      const double from = std::max(set.settling_time, pulse.t0 - 5.0);
      double before = 0, peak = 0, last_out = -1;
      for (int k = 0; k < trace.used; ++k) {
        const double t = trace.rows(k, 0), e = std::abs(trace.rows(k, 1 + 6 + i) - trace.rows(k, 1 + i));
        if (t >= from && t < pulse.t0) before = std::max(before, e);
        if (t < pulse.t0) continue;
        peak = std::max(peak, e);
        if (e > before + sim::kRecoveryTolerance) last_out = t;
      }
      EXPECT_EQ(r.pulse_peak, peak);
      const double recovery = last_out < 0 ? 0 : last_out + h - pulse.t0;
      EXPECT_NEAR(r.recovery, recovery, 1e-12);
      recovered += last_out > pulse.t0;
    }
  }
  EXPECT_GT(recovered, 0) << "no run left the band after the pulse: recovery is untested";
}

// The two-link arm runs through the same kernel.
TEST(FastRollout, TwoLinkArmMatchesTheReferenceRollout) {
  const sim::Problem p = io::load_problem(test::source_path("problems/arm2_demo.yaml"));
  for (const auto& c : p.cases) {
    const sim::CaseGrid grid = sim::make_grid(c, p.settings);
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      sim::SimSettings set = p.settings;
      set.mode = mode;
      const auto& truth = std::get<model::TwoLinkArm>(p.truth);
      const auto& nominal = std::get<model::TwoLinkArm>(p.nominal);
      const auto oracle = sim::rollout(truth, nominal, c, set, c.design);
      const auto fast = sim::rollout_fast(truth, nominal, c, grid, set, c.design, true);
      ExpectSameRun(fast, oracle, oracle.diverged ? 1e-6 : kTol,
                    c.name + " " + std::string(sim::to_string(mode)));
    }
  }
}

// Nothing in the time loop allocates: a run of 1400 steps makes exactly as many allocations as
// one of 10 (the disturbance's pulse magnitudes, set up before the loop), none without a pulse.
TEST(FastRollout, TimeLoopDoesNotAllocate) {
  const auto& p = Robust();
  const auto& truth = std::get<model::PprRobot>(p.sim.truth);
  const auto& nominal = std::get<model::PprRobot>(p.sim.nominal);
  for (const auto& c : p.sim.cases)
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      std::vector<long> counts;
      for (int steps : {10, p.sim.settings.steps}) {
        sim::SimSettings set = p.sim.settings;
        set.mode = mode;
        set.steps = steps;
        const sim::CaseGrid grid = sim::make_grid(c, set);
        const model::PprRobot* t[] = {&truth, &truth};
        const sim::Scenario* s[] = {&c, &c};
        sim::RolloutResult<double> out[2];
        counts.push_back(test::allocations_during([&] {
          sim::rollout_batch(t, s, 2, nominal, grid, set, c.design, true, out);
          sim::rollout_fast(truth, nominal, c, grid, set, c.design, true);
        }));
      }
      if (counts[0] < 0) GTEST_SKIP() << "allocations cannot be counted in this build";
      EXPECT_EQ(counts[0], counts[1]) << c.name;
      if (c.disturbance.pulses.empty()) {
        EXPECT_EQ(counts[1], 0) << c.name;
      }
    }
}


// With substeps (the stiff wrist at 100 Hz, four RK4 steps per sample, an armature on the
// shoulder and wrists of more damping than the nominal model's in the batch; less would be
// over-compensated by the held u, a sampled loop that is unstable in fact) the fast path, its batch and its Jets
// still compute what the reference rollout computes.
class FastRolloutSubsteps : public test::TempDirTest {
 protected:
  FastRolloutSubsteps() : TempDirTest("sltune_fast_substeps_") {}
};

TEST_F(FastRolloutSubsteps, MatchTheReferenceRollout) {
  const std::string urdf = Write("wrist.urdf", test::WristUrdf());
  const sim::Problem p = io::load_problem(Write("wrist.yaml", test::WristProblem(urdf, "4")));
  const auto& nominal = std::get<model::UrdfRobot2>(p.nominal);
  const sim::Scenario& c = p.cases[0];
  const sim::CaseGrid grid = sim::make_grid(c, p.settings, 4);
  std::vector<model::UrdfRobot2> truths;
  for (double damping : {0.5, 0.6, 0.7}) {  // h lambda <= 1.76 at 4 steps
    model::UrdfRobot2 t = nominal;
    t.p[nominal.model->friction_index() + 2] = damping;      // the wrist's viscous friction
    t.p[nominal.model->armature_index()] = 0.05 * damping;   // the shoulder's armature
    truths.push_back(t);
  }
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    sim::SimSettings set = p.settings;
    set.mode = mode;
    const std::string what(sim::to_string(mode));
    std::vector<sim::RolloutResult<double>> batched(truths.size());
    std::vector<const model::UrdfRobot2*> ptrs;
    std::vector<const sim::Scenario*> scs;
    for (const auto& t : truths) {
      ptrs.push_back(&t);
      scs.push_back(&c);
    }
    sim::rollout_batch(ptrs.data(), scs.data(), static_cast<int>(truths.size()), nominal, grid,
                       set, c.design, true, batched.data());
    for (size_t k = 0; k < truths.size(); ++k) {
      const auto oracle = sim::rollout(truths[k], nominal, c, set, c.design);
      ASSERT_FALSE(oracle.diverged) << what;
      ExpectSameRun(sim::rollout_fast(truths[k], nominal, c, grid, set, c.design, true), oracle,
                    kTol, what + " scalar");
      ExpectSameRun(batched[k], oracle, kTol, what + " batch");
    }
    control::Design<sim::Jet8> d = c.design.cast<sim::Jet8>();
    for (int k = 0; k < 7; ++k) d[k].v[k] = 1.0;
    ExpectSameRun(sim::rollout_fast(truths[0], nominal, c, grid, set, d, true),
                  sim::rollout(truths[0], nominal, c, set, d), kTol, what + " Jet");
  }
}

}  // namespace

// What the grasp's and the pushes' tests share: every rollout path of the Panda
// (problems/panda_robust.yaml) on a case against the reference rollout.
#pragma once

#include <ceres/jet.h>

#include <string>

#include "../test_util.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/model/urdf_robot.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/rollout.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::test {

/// A batch of the Panda's validation arms on case `c`, 400 samples, on the ideal loop in both
/// readings and on the problem's real loop: the SIMD batch's ISE per joint equals the reference
/// rollout's to 1e-9, and so do the Jets' (their derivatives to 1e-7) on the ideal loop;
/// `moved(oracle, plain, joint, arm)` checks that what `c` adds changed the reference run from
/// `plain`'s (the case without it).
template <class Moved>
void ExpectEveryPathAgreesOnThePanda(const tune::TuneProblem& p, const sim::Scenario& c,
                                     const sim::Scenario& plain, Moved&& moved) {
  using Panda = model::UrdfRobotT<7>;
  const auto plants = eval::validation_plants(p.sim, p.eval.uncertainty);
  const int w = sim::batch_width();
  const Panda* truths[sim::kMaxBatchWidth];
  for (int l = 0; l < w; ++l) truths[l] = &std::get<Panda>(plants[l].plant);
  const auto& nominal = std::get<Panda>(p.sim.nominal);
  for (bool real : {false, true})
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      if (real && mode == sim::Mode::kContinuous) continue;  // the real loop is sampled
      SCOPED_TRACE(std::string(sim::to_string(mode)) + (real ? ", real loop" : ""));
      sim::SimSettings set = p.sim.settings;
      set.steps = 400;
      set.mode = mode;
      if (!real) set.loop = {};
      const sim::CaseGrid grid = sim::make_grid(c, set);
      const sim::Scenario* scenarios[sim::kMaxBatchWidth];
      for (int l = 0; l < w; ++l) scenarios[l] = &c;
      sim::RolloutResult<double> out[sim::kMaxBatchWidth];
      sim::rollout_batch(truths, scenarios, w, nominal, grid, set, c.design, false, out);
      for (int l = 0; l < w; ++l) {
        const auto oracle = sim::rollout(*truths[l], nominal, c, set, c.design);
        const auto alone = sim::rollout(*truths[l], nominal, plain, set, c.design);
        ASSERT_FALSE(oracle.diverged);
        for (int i = 0; i < 7; ++i) {
          EXPECT_NEAR(out[l].whole.ise(i), oracle.whole.ise(i), 1e-9 * oracle.whole.ise(i) + 1e-18)
              << "joint " << i << ", arm " << l;
          moved(oracle, alone, i, l);
        }
      }
      if (real) continue;
      control::Design<sim::Jet8> dj = c.design.cast<sim::Jet8>();
      dj.k1d.v[0] = dj.alpha_d.v[1] = 1;
      const auto jet = sim::rollout_fast(*truths[0], nominal, c, grid, set, dj);
      const auto oracle = sim::rollout(*truths[0], nominal, c, set, dj);
      for (int i = 0; i < 7; ++i) {
        EXPECT_NEAR(jet.whole.ise(i).a, oracle.whole.ise(i).a, 1e-9 * oracle.whole.ise(i).a);
        for (int k = 0; k < 2; ++k)
          EXPECT_NEAR(jet.whole.ise(i).v[k], oracle.whole.ise(i).v[k],
                      1e-7 * std::abs(oracle.whole.ise(i).v[k]) + 1e-15);
      }
    }
}

}  // namespace sltune::test

// Pushes in the robot's units. A torque pulse acts through the true plant's M(q)^-1: on one
// joint it is the acceleration pulse tau / M. A wrench on a link acts through J(q)^T
// (UrdfKdlRandom checks that against KDL's Jacobian). Every rollout path carries both: the
// SIMD batch and the Jets as the reference, on the Panda's real loop too. And the problem
// file's keys and refusals.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "../test_util.hpp"
#include "panda_paths.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/urdf_file.hpp"
#include "sltune/model/urdf_robot.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::test {
namespace {

constexpr const char* kPendulum = R"(<robot name="pendulum">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.3 0 0"/><mass value="2"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <joint name="swing" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
</robot>
)";

class Pushes : public TempDirTest {
 protected:
  Pushes() : TempDirTest("sltune_pushes_") {}
};

// One revolute joint: M = izz + m r^2 (+ armature) whatever q, so 2 N m over 0.3 s is
// 2 / M rad/s^2 over the same 0.3 s, sample by sample in both readings.
TEST_F(Pushes, ATorquePulseOnOneJointIsTheAccelerationPulseOverItsInertia) {
  io::UrdfSettings s;
  s.gravity = {0, -9.81, 0};
  const auto model = io::load_urdf(Write("pendulum.urdf", kPendulum), s);
  const model::UrdfRobotT<1> plant{model, model->nominal};
  Mat<double, 1> M;
  Vec<double, 1> F;
  plant.dynamics(Vec<double, 1>(0.4), Vec<double, 1>(0.0), M, F);
  EXPECT_NEAR(M(0, 0), 0.05 + 2 * 0.09, 1e-12);
  sim::Scenario torque;
  torque.name = "push";
  torque.reference.resize(1);
  torque.reference[0].offset = 0.2;
  torque.q0 = {0.1};
  torque.qd0 = torque.dhat0 = {0.0};
  torque.disturbance.constant = {0.0};
  torque.disturbance.pulses = {{0, 2.0, 0.5, 0.8, true}};
  sim::Scenario accel = torque;
  accel.disturbance.pulses = {{0, 2.0 / M(0, 0), 0.5, 0.8, false}};
  const control::Design<double> d = MakeDesign({25, 10, 1, 0.5, 4, 25, 10});
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    SCOPED_TRACE(sim::to_string(mode));
    sim::SimSettings set;
    set.step = 0.01;
    set.steps = 200;
    set.mode = mode;
    sim::Trace a(1, set.steps + 1), b(1, set.steps + 1), none(1, set.steps + 1);
    sim::rollout(plant, plant, torque, set, d, &a);
    sim::rollout(plant, plant, accel, set, d, &b);
    sim::Scenario still = torque;
    still.disturbance.pulses.clear();
    sim::rollout(plant, plant, still, set, d, &none);
    ASSERT_EQ(a.used, set.steps + 1);
    for (int k = 0; k < a.used; ++k)
      for (int c = 1; c < a.rows.cols(); ++c)
        ASSERT_NEAR(a.rows(k, c), b.rows(k, c), 1e-12 * std::max(1.0, std::abs(b.rows(k, c))))
            << "sample " << k << ", column " << c;
    EXPECT_GT(std::abs(a.rows(80, 1) - none.rows(80, 1)), 1e-3) << "the pulse moved the arm";
    // The fast path (one lane) carries the pulse as the reference does.
    const sim::CaseGrid grid = sim::make_grid(torque, set);
    const auto fast = sim::rollout_fast(plant, plant, torque, grid, set, d);
    const auto ref = sim::rollout(plant, plant, accel, set, d);
    EXPECT_NEAR(fast.whole.ise(0), ref.whole.ise(0), 1e-11 * ref.whole.ise(0));
  }
}

// The Panda with a torque pulse on joint 4 and a push on the flange: the SIMD batch and the Jets
// agree with the reference rollout as they do without pushes, on the ideal and the real loop
// (elastic joints: the push acts on the link side), and the pushes change the runs.
TEST_F(Pushes, EveryRolloutPathCarriesThem) {
  const tune::TuneProblem p = io::load_tune_problem(source_path("problems/panda_robust.yaml"));
  const auto& nominal = std::get<model::UrdfRobotT<7>>(p.sim.nominal);
  sim::Scenario c = p.sim.cases[0];
  const sim::Scenario plain = c;
  c.disturbance.pulses.push_back({3, 8.0, 0.05, 0.15, true});
  const auto& frames = nominal.model->frames;
  ASSERT_TRUE(frames.count("panda_link8")) << "the Panda's flange link";
  sim::LinkPush push;
  push.link = "panda_link8";
  push.frame = frames.at("panda_link8");
  push.world = true;
  push.force = {0, 15, -20};
  push.moment = {0, 0, 1};
  push.t0 = 0.1;
  push.t1 = 0.2;
  c.disturbance.pushes.push_back(push);
  ExpectEveryPathAgreesOnThePanda(
      p, c, plain, [](const auto& oracle, const auto& still, int i, int l) {
        EXPECT_GT(std::abs(oracle.whole.max_abs(i) / still.whole.max_abs(i) - 1), 1e-4)
            << "joint " << i << ", arm " << l << ": the pushes moved it";
      });
}

TEST(PushesFile, AreReadWithTheirUnitsAndRefusedInOneLine) {
  const std::string file = source_path("tests/data/x.yaml");
  const std::string text = ReadFile(source_path("tests/data/tiny_urdf_tune.yaml"));
  const std::string key = "  constant: {q1: 0.3, q2: -0.2}\n";
  ASSERT_NE(text.find(key), std::string::npos);
  auto with = [&](const std::string& lines) { return Replace(text, key, key + lines); };
  const std::string good = with(
      "  pulses: [{coord: q2, torque: 1.5, from: 1, to: 1.2}, {coord: q1, magnitude: 2, from: 2, "
      "to: 2.1}]\n"
      "  pushes: [{link: tip, force: [0, -10, 0], frame: world, from: 1.5, to: 1.6}]\n");
  const sim::Problem p = io::load_problem_text(good, file);
  const sim::Disturbance& d = p.cases[0].disturbance;
  ASSERT_EQ(d.pulses.size(), 2u);
  EXPECT_TRUE(d.pulses[0].torque);
  EXPECT_EQ(d.pulses[0].magnitude, 1.5);
  EXPECT_FALSE(d.pulses[1].torque);
  ASSERT_EQ(d.pushes.size(), 1u);
  EXPECT_TRUE(d.pushes[0].world);
  EXPECT_EQ(d.pushes[0].force(1), -10);
  EXPECT_EQ(d.pushes[0].frame.body, 1) << "the tip is fixed to the second link";
  const std::string both =
      with("  pulses: [{coord: q2, torque: 1.5, magnitude: 1, from: 1, to: 2}]\n");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_problem_text(both, file); }, file,
                                  PositionOf(both, "{coord: q2, torque"),
                                  {"one of magnitude", "torque (N m"}));
  const std::string typo = with("  pushes: [{link: tipp, force: [0, 0, 1], from: 1, to: 2}]\n");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_problem_text(typo, file); }, file,
                                  PositionOf(typo, "tipp"),
                                  {"no link 'tipp'", "did you mean 'tip'", "base"}));
  const std::string nothing = with("  pushes: [{link: tip, from: 1, to: 2}]\n");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_problem_text(nothing, file); }, file,
                                  PositionOf(nothing, "{link: tip, from"),
                                  {"a force [N] or a moment"}));
  const std::string base = with("  pushes: [{link: base, moment: [0, 0, 1], from: 1, to: 2}]\n");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_problem_text(base, file); }, file,
                                  PositionOf(base, "base, moment"), {"fixed to the base"}));
  const std::string ppr = ReadFile(source_path("tests/data/tiny_tune.yaml"));
  const std::string pkey = "disturbance:\n";
  ASSERT_NE(ppr.find(pkey), std::string::npos);
  const std::string link =
      Replace(ppr, pkey, pkey + "  pushes: [{link: arm, force: [1, 0, 0], from: 1, to: 2}]\n");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_problem_text(link, file); }, file,
                                  PositionOf(link, "arm, force"),
                                  {"need a plant read from a URDF"}));
}

}  // namespace
}  // namespace sltune::test

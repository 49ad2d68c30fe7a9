// The grasp: a part the true arm holds over a case's window (plant.grasp, cases[].grasp), which
// the controller's model never holds. Before the grasp the run is the arm's alone; from it on,
// the run of the arm holding the part, begun from the state at the grasp, bit for bit; every
// rollout path holds it; the problem file's keys and refusals.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "../test_util.hpp"
#include "panda_paths.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::test {
namespace {

constexpr const char* kPendulum = R"(name: grasp
plant:
  model: urdf
  file: pendulum.urdf
  gravity: [0, -9.81, 0]
  grasp: {link: arm, mass: 1.5, com: [0.5, 0, 0]}
simulation: {step: 0.01, horizon: 2, substeps: 1}
cases:
  - name: pick
    reference: {swing: {constant: 0.2}}
    initial: {q: {swing: 0.1}}
    grasp: {from: 0.8}
    gains: {k1d: 25, k2d: 10, alpha1: 1, alpha2: 0.5, alpha_d: 4, k1_0: 25, k2_0: 10}
)";

constexpr const char* kPendulumUrdf = R"(<robot name="pendulum">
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

class Grasp : public TempDirTest {
 protected:
  Grasp() : TempDirTest("sltune_grasp_") {}
  sim::Problem Load(const std::string& text) {
    Write("pendulum.urdf", kPendulumUrdf);
    return io::load_problem(Write("grasp.yaml", text));
  }
};

// Trace columns of one joint: t, q, q', r, u, k1, k2, d_hat.
TEST_F(Grasp, TheRunIsTheArmsAloneBeforeAndTheArmHoldingThePartFromTheGraspOn) {
  const sim::Problem p = Load(kPendulum);
  using Arm = model::UrdfRobotT<1>;
  const Arm& truth = std::get<Arm>(p.truth);
  const Arm& nominal = std::get<Arm>(p.nominal);
  const Arm held = truth.holding_part();
  Mat<double, 1> M, Mh;
  Vec<double, 1> F, Fh;
  truth.dynamics(Vec<double, 1>(0.4), Vec<double, 1>(0.0), M, F);
  held.dynamics(Vec<double, 1>(0.4), Vec<double, 1>(0.0), Mh, Fh);
  EXPECT_NEAR(Mh(0, 0) - M(0, 0), 1.5 * 0.25, 1e-12) << "the part's m r^2";
  EXPECT_NEAR(Fh(0) - F(0), 1.5 * 9.81 * 0.5 * std::cos(0.4), 1e-12) << "and its weight's torque";
  const sim::Scenario& sc = p.cases[0];
  ASSERT_EQ(sc.grasp.from, 0.8);
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    SCOPED_TRACE(sim::to_string(mode));
    sim::SimSettings set = p.settings;
    set.mode = mode;
    const int K = set.steps, g = 80;  // the grasp's sample
    sim::Trace with(1, K + 1), alone(1, K + 1);
    sim::rollout(truth, nominal, sc, set, sc.design, &with);
    sim::Scenario no = sc;
    no.grasp = {};
    sim::rollout(truth, nominal, no, set, sc.design, &alone);
    for (int k = 0; k < g; ++k)
      for (int c = 1; c < 8; ++c)
        ASSERT_EQ(Bits(with.rows(k, c)), Bits(alone.rows(k, c))) << "sample " << k;
    EXPECT_GT(std::abs(with.rows(K, 1) - alone.rows(K, 1)), 1e-6) << "the part moved the arm";
    if (mode == sim::Mode::kSampled) continue;  // its e2' by backward difference has a memory
    // The arm holding the part from the start, begun from the state at the grasp.
    sim::Scenario from = no;
    from.q0 = {with.rows(g, 1)};
    from.qd0 = {with.rows(g, 2)};
    from.dhat0 = {with.rows(g, 7)};
    from.design.k1_0 = with.rows(g, 5);
    from.design.k2_0 = with.rows(g, 6);
    set.steps = K - g;
    sim::Trace after(1, K - g + 1);
    sim::rollout(held, nominal, from, set, from.design, &after);
    for (int k = 0; k <= K - g; ++k)
      for (int c = 1; c < 8; ++c)
        ASSERT_EQ(Bits(after.rows(k, c)), Bits(with.rows(g + k, c))) << "sample " << g + k;
  }
}

// The Panda picking a 1.5 kg part at 0.1 s: the SIMD batch and the Jets agree with the
// reference rollout on the ideal and the real loop, and the part changes the runs.
TEST_F(Grasp, EveryRolloutPathHoldsThePart) {
  std::string text = ReadFile(source_path("problems/panda_robust.yaml"));
  text = Replace(text, "  file: ../robots/panda.urdf\n",
                 "  file: ../robots/panda.urdf\n"
                 "  grasp: {link: panda_link8, mass: 1.5, com: [0, 0, 0.12]}\n");
  const tune::TuneProblem p = io::load_tune_problem_text(text, source_path("problems/x.yaml"));
  sim::Scenario c = p.sim.cases[0];
  const sim::Scenario plain = c;
  c.grasp.from = 0.1;
  ExpectEveryPathAgreesOnThePanda(
      p, c, plain, [](const auto& oracle, const auto& alone, int i, int l) {
        EXPECT_NE(oracle.whole.ise(i), alone.whole.ise(i)) << "joint " << i << ", arm " << l;
      });
  const auto& nominal = std::get<model::UrdfRobotT<7>>(p.sim.nominal);
  // The part's mass is a parameter like any other: uncertain, and the training plants differ.
  EXPECT_NE(
      std::find(nominal.model->param_names.begin(), nominal.model->param_names.end(), "grasp.mass"),
      nominal.model->param_names.end());
}

TEST_F(Grasp, IsReadFromTheProblemFileAndRefusedInOneLine) {
  const std::string file = (dir_ / "grasp.yaml").string();
  const sim::Problem p =
      Load(Replace(kPendulum, "grasp: {from: 0.8}", "grasp: {from: 0.8, to: 1.5}"));
  EXPECT_EQ(p.cases[0].grasp.to, 1.5);
  const std::string link = Replace(kPendulum, "link: arm,", "link: amr,");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { Load(link); }, file, PositionOf(link, "amr"),
                                  {"no link 'amr'", "did you mean 'arm'"}));
  const std::string back = Replace(kPendulum, "grasp: {from: 0.8}", "grasp: {from: 0.8, to: 0.5}");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { Load(back); }, file, PositionOf(back, "0.5}"),
                                  {"release time after 'from'"}));
  const std::string none =
      Replace(kPendulum, "  grasp: {link: arm, mass: 1.5, com: [0.5, 0, 0]}\n", "");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { Load(none); }, file, PositionOf(none, "{from: 0.8}"),
                                  {"no part to grasp", "plant.grasp"}));
}

}  // namespace
}  // namespace sltune::test

// The second engine: MuJoCo's dynamics of a URDF plant as crosscheck builds it against sltune's
// own (M(q) and the bias forces at random states, on the shipped arms' true plants), and a gain
// file's deployed controller run in MuJoCo against sltune's sampled run of the same plant, with
// the same RK4 and the same real loop: the two trajectories agree to what the engines' different
// floating-point orders allow.
#include "sltune/app/crosscheck.hpp"

#include <gtest/gtest.h>

#include <random>

#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/io/controller_file.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::test {
namespace {

// `f()` throws a one-line ConfigError naming every phrase.
::testing::AssertionResult ThrowsConfigError(const std::function<void()>& f,
                                             const std::vector<std::string>& phrases) {
  try {
    f();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    for (const std::string& phrase : phrases)
      if (what.find(phrase) == std::string::npos || what.find('\n') != std::string::npos)
        return ::testing::AssertionFailure() << "\"" << what << "\" lacks \"" << phrase << "\"";
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "no ConfigError";
}

class Crosscheck : public TempDirTest {
 protected:
  Crosscheck() : TempDirTest("sltune_crosscheck_test_") {}
  void SetUp() override {
    TempDirTest::SetUp();
    if (!app::has_mujoco()) GTEST_SKIP() << "this build has no MuJoCo";
  }

  /// A gain file of `p`'s own gains per case, with its deployment metadata, beside the problem.
  std::string OwnGains(const sim::Problem& p) const {
    io::GainSet g;
    for (const sim::Scenario& sc : p.cases) g.per_case[sc.name] = sc.design;
    g.metadata = io::deployment_metadata(p, {sim::Mode::kSampled});
    const std::string path = (dir_ / "gains.yaml").string();
    io::write_gains(path, g);
    return path;
  }
};

// At 20 random states of each arm (positions over +-pi, velocities over +-2 rad/s) MuJoCo's
// M(q) and C q' + G (plus sltune's friction) equal sltune's M(q) and F(q, q') to 1e-10 of
// their size: the URDF compiled by MuJoCo, with sltune's mass properties per moving body,
// against sltune's CRBA and Newton-Euler. The PPR robot has prismatic joints; the arms carry a
// payload, armature and friction.
TEST_F(Crosscheck, MujocosDynamicsAreSltunes) {
  for (const char* name : {"problems/ppr_paper_urdf.yaml", "problems/ur5e_task.yaml",
                           "problems/panda_robust.yaml", "problems/iiwa_pick.yaml"}) {
    SCOPED_TRACE(name);
    const sim::Problem p = io::load_problem(source_path(name));
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI), speed(-2, 2);
    std::visit(
        [&](const auto& plant) {
          constexpr int N = std::decay_t<decltype(plant)>::kDof;
          if constexpr (requires { plant.model->limits; }) {
            for (int trial = 0; trial < 20; ++trial) {
              Vec<double, N> q, qd;
              for (int i = 0; i < N; ++i) {
                q(i) = angle(rng);
                qd(i) = speed(rng);
              }
              Eigen::MatrixXd M_mj;
              VecX<double> bias_mj;
              app::mujoco_dynamics(p, p.truth, q, qd, M_mj, bias_mj);
              Mat<double, N> M;
              Vec<double, N> F;
              plant.dynamics(plant.config(q), qd, M, F);
              EXPECT_LE((M_mj - M).cwiseAbs().maxCoeff(), 1e-10 * M.cwiseAbs().maxCoeff());
              EXPECT_LE((bias_mj - F).cwiseAbs().maxCoeff(),
                        1e-10 * std::max(1.0, F.cwiseAbs().maxCoeff()));
            }
          } else {
            ADD_FAILURE() << "not a URDF plant";
          }
        },
        p.truth);
  }
}

// The shipped arms' own gains in MuJoCo and in sltune, on their true plants with their
// disturbances (a constant and a pulse through MuJoCo's M(q); the iiwa's torque push through
// J^T), payloads and the iiwa's grasp: the UR5e on the ideal loop, and the real loops of
// ur5e_task, the Panda and the iiwa (one sample of delay, a differenced and filtered velocity,
// the drive) on their rigid arms, without the encoders' rounding (a difference in the last bit
// would move a reading by a whole step). Both engines hold, and their trajectories agree to
// 1e-9 rad.
TEST_F(Crosscheck, TheSameControllerTracksTheSameInMujoco) {
  for (const char* name : {"problems/ur5e_robust.yaml", "problems/ur5e_task.yaml",
                           "problems/panda_robust.yaml", "problems/iiwa_pick.yaml"}) {
    SCOPED_TRACE(name);
    sim::Problem p = io::load_problem(source_path(name));
    p.settings.loop.elastic = false;
    p.settings.loop.position_resolution.clear();
    p.settings.loop.position_noise.clear();
    p.settings.loop.velocity_noise.clear();
    const app::Crosscheck x = app::crosscheck(p, OwnGains(p));
    ASSERT_EQ(x.cases.size(), p.cases.size());
    for (const app::CrosscheckCase& c : x.cases) {
      SCOPED_TRACE(c.name);
      EXPECT_FALSE(c.diverged_mujoco);
      EXPECT_FALSE(c.diverged_sltune);
      EXPECT_LE(c.max_dq, 1e-9);
      for (size_t i = 0; i < c.rms_mujoco.size(); ++i) {
        EXPECT_NEAR(c.rms_mujoco[i], c.rms_sltune[i], 1e-6 * c.rms_sltune[i] + 1e-12);
        EXPECT_NEAR(c.peak_u_mujoco[i], c.peak_u_sltune[i], 1e-6 * c.peak_u_sltune[i]);
      }
    }
    EXPECT_NE(x.summary().find("crosscheck " + p.cases.front().name + ": MuJoCo holds"),
              std::string::npos)
        << x.summary();
  }
}

// What MuJoCo cannot run here is refused in one line: a plant not read from a URDF, elastic
// joints.
TEST_F(Crosscheck, RefusesWhatItCannotRun) {
  const sim::Problem ppr = io::load_problem(source_path("problems/ppr_paper.yaml"));
  EXPECT_TRUE(ThrowsConfigError([&] { app::crosscheck(ppr, OwnGains(ppr)); },
                                {"crosscheck needs a plant read from a URDF"}));
  const sim::Problem panda = io::load_problem(source_path("problems/panda_robust.yaml"));
  ASSERT_TRUE(panda.settings.loop.elastic);
  EXPECT_TRUE(ThrowsConfigError([&] { app::crosscheck(panda, OwnGains(panda)); },
                                {"elastic joints", "no MuJoCo counterpart"}));
}

}  // namespace
}  // namespace sltune::test

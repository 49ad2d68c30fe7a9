// The second engine: MuJoCo's dynamics of a URDF plant as crosscheck builds it against sltune's
// own (M(q) and the bias forces at random states, on the shipped arms' true plants), and a gain
// file's deployed controller run in MuJoCo against sltune's sampled run of the same plant, with
// the same RK4 and the same real loop: the two trajectories agree to what the engines' different
// floating-point orders allow.
#include "sltune/app/crosscheck.hpp"

#include <gtest/gtest.h>

#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/eval/compare.hpp"
#include "sltune/eval/verify.hpp"
#include "sltune/io/controller_file.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/verify_report.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::test {
namespace {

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
// payload, armature and friction; the last UR5e is read from MJCF (the MJCF compiled by MuJoCo).
TEST_F(Crosscheck, MujocosDynamicsAreSltunes) {
  for (const char* name :
       {"problems/ppr_paper_urdf.yaml", "problems/ur5e_task.yaml", "problems/panda_robust.yaml",
        "problems/iiwa_pick.yaml", "problems/ur5e_mjcf.yaml"}) {
    SCOPED_TRACE(name);
    const sim::Problem p = io::load_problem(source_path(name));
    AtRandomStates(p.truth, 7, [&](const auto& q, const auto& qd, const auto& M, const auto& F) {
      Eigen::MatrixXd M_mj;
      VecX<double> bias_mj;
      app::mujoco_dynamics(p, p.truth, q, qd, M_mj, bias_mj);
      EXPECT_LE((M_mj - M).cwiseAbs().maxCoeff(), 1e-10 * M.cwiseAbs().maxCoeff());
      EXPECT_LE((bias_mj - F).cwiseAbs().maxCoeff(),
                1e-10 * std::max(1.0, F.cwiseAbs().maxCoeff()));
    });
  }
}

// The shipped arms' own gains in MuJoCo and in sltune, on their true plants with their
// disturbances (a constant and a pulse through MuJoCo's M(q); the iiwa's torque push through
// J^T), payloads and the iiwa's grasp: the UR5e on the ideal loop, and the real loops of
// ur5e_task, ur5e_mjcf (the arm read from MJCF, its gain file recording the MJCF), the Panda
// and the iiwa (one sample of delay, a differenced and filtered velocity,
// the drive) on their rigid arms, without the encoders' rounding (a difference in the last bit
// would move a reading by a whole step). Both engines hold, and their trajectories agree to
// 1e-9 rad.
TEST_F(Crosscheck, TheSameControllerTracksTheSameInMujoco) {
  for (const char* name :
       {"problems/ur5e_robust.yaml", "problems/ur5e_task.yaml", "problems/panda_robust.yaml",
        "problems/iiwa_pick.yaml", "problems/ur5e_mjcf.yaml"}) {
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

// MuJoCo's own integrator, semi-implicit Euler at its default 2 ms step (the UR5e MJCF sets
// none; here also the loop's period, so one step a sample), is another method than the RK4 both
// engines run otherwise: its trajectory leaves sltune's by more than rounding, yet by less than a
// tenth of the tracking error, and it tracks the same to 10 %. That difference is the
// integrator's share, which the RK4 run beside it (1e-9) shows is all of it.
TEST_F(Crosscheck, MujocosOwnIntegratorIsTheIntegratorsShare) {
  sim::Problem p = io::load_problem(source_path("problems/ur5e_mjcf.yaml"));
  p.settings.loop.velocity_noise.clear();
  app::CrosscheckOptions o;
  o.default_integrator = true;
  const app::Crosscheck x = app::crosscheck(p, OwnGains(p), o);
  ASSERT_EQ(x.cases.size(), 2 * p.cases.size());
  for (size_t k = 0; k < x.cases.size(); k += 2) {
    const app::CrosscheckCase &rk4 = x.cases[k], &euler = x.cases[k + 1];
    SCOPED_TRACE(rk4.name);
    EXPECT_TRUE(rk4.integrator.empty());
    EXPECT_EQ(euler.integrator, "Euler, 0.002 s");
    EXPECT_FALSE(euler.diverged_mujoco);
    EXPECT_LE(rk4.max_dq, 1e-9);
    const double error = *std::max_element(rk4.rms_sltune.begin(), rk4.rms_sltune.end());
    EXPECT_GT(euler.max_dq, 1e-9);
    EXPECT_LT(euler.max_dq, 0.1 * error);
    for (size_t i = 0; i < euler.rms_mujoco.size(); ++i)
      EXPECT_NEAR(euler.rms_mujoco[i], rk4.rms_sltune[i], 0.1 * rk4.rms_sltune[i]);
  }
}

// The worst plants verify finds run in MuJoCo too. A verification of ur5e_robust's own gains (a
// small search, no certificate) is written as verify.json and read back as box plants: one per
// distinct worst point of each case's sampled row, each the plant verify reported there. Each
// runs in MuJoCo and in sltune, and the trajectories agree to 1e-9 rad. A verify.json of another
// box, or without the set named, is refused.
TEST_F(Crosscheck, RunsTheWorstPlantsVerifyFound) {
  const tune::TuneProblem tp = io::load_tune_problem(source_path("problems/ur5e_robust.yaml"));
  eval::VerifyOptions o;
  o.search_points = 8;
  o.polish_iterations = 0;
  o.certificate = false;
  const eval::Verification v = eval::verify(tp.sim, tp.eval, {eval::problem_gains(tp.sim)}, o);
  const std::string json = (dir_ / "verify.json").string();
  WriteFile(json, io::verification_json(v));
  const std::vector<app::BoxPlant> box = app::verify_plants(tp.sim, tp.eval.uncertainty, json);
  std::vector<std::pair<std::string, std::vector<double>>> expected;  // (case, values)
  for (size_t c = 0; c < v.cases.size(); ++c)
    for (size_t m = 0; m < v.modes.size(); ++m) {
      if (v.modes[m] != "sampled") continue;
      std::set<std::vector<double>> seen;
      for (const eval::WorstCase& w : v.at(0, c, m).worst)
        if (seen.insert(w.plant.unit).second) expected.emplace_back(v.cases[c], w.plant.values);
    }
  ASSERT_EQ(box.size(), expected.size());
  for (size_t k = 0; k < box.size(); ++k) {
    EXPECT_EQ(box[k].case_name, expected[k].first);
    EXPECT_EQ(box[k].sample.label.rfind("worst ", 0), 0u) << box[k].sample.label;
    std::visit(
        [&](const auto& plant) {
          for (size_t j = 0; j < tp.eval.uncertainty.params.size(); ++j)
            EXPECT_EQ(plant.p[tp.eval.uncertainty.params[j].index], expected[k].second[j]);
        },
        box[k].sample.plant);
  }
  const app::Crosscheck x = app::crosscheck(tp.sim, OwnGains(tp.sim), {box});
  ASSERT_EQ(x.cases.size(), tp.sim.cases.size() + box.size());
  for (const app::CrosscheckCase& c : x.cases) {
    SCOPED_TRACE(c.name + " " + c.plant);
    EXPECT_EQ(c.diverged_mujoco, c.diverged_sltune);
    EXPECT_LE(c.max_dq, 1e-9);
  }
  EXPECT_EQ(x.cases[1].plant, box.front().sample.label);
  EXPECT_NE(x.summary().find("(" + box.front().sample.label + "): MuJoCo"), std::string::npos);

  eval::Uncertainty wider = tp.eval.uncertainty;
  wider.params[0].hi *= 2;
  EXPECT_TRUE(ThrowsConfigError([&] { app::verify_plants(tp.sim, wider, json); },
                                {"verify.json", "another uncertainty box"}));
  EXPECT_TRUE(ThrowsConfigError([&] { app::verify_plants(tp.sim, tp.eval.uncertainty, json, "x"); },
                                {"no gain set 'x'"}));
  WriteFile(json, "{\"rows\": [");
  EXPECT_TRUE(ThrowsConfigError([&] { app::verify_plants(tp.sim, tp.eval.uncertainty, json); },
                                {"not JSON"}));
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

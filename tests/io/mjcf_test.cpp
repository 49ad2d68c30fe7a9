// Robots from MJCF (io::load_mjcf), checked against MuJoCo itself: sltune's M(q) and bias
// forces of the tree it converts equal MuJoCo's mj_fullM and qfrc_bias (plus its damping) of
// the same file at random states, on a hand-written MJCF with joint anchors off the body frames,
// oblique hinge and slide axes, armature, damping, welded bodies and a branch, and on every
// shipped URDF converted to MJCF by MuJoCo (mj_saveLastXML). The shipped UR5e MJCF, written
// from the URDF's digits, gives the URDF's own dynamics (plus its armature and damping). What
// the tree cannot be is refused in one line.
#include <gtest/gtest.h>

#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/io/controller_file.hpp"
#include "sltune/io/mjcf_file.hpp"
#include "sltune/io/problem_file.hpp"

#ifdef SLTUNE_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include <regex>
#endif

namespace sltune::test {
namespace {

#ifndef SLTUNE_WITH_MUJOCO

TEST(Mjcf, ABuildWithoutMujocoSaysSo) {
  EXPECT_TRUE(ThrowsConfigError([] { io::load_mjcf(source_path("robots/ur5e.xml")); },
                                {"ur5e.xml", "this build of sltune has no MuJoCo"}));
}

#else

// Joint anchors off the body frames (jnt_pos != 0), oblique hinge and slide axes, rotated body
// and inertia frames, a full inertia tensor, armature and damping; a welded body with mass
// between two moving ones, a massless welded body at the end, and a second branch.
constexpr const char* kOblique = R"(<mujoco model="oblique">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option gravity="0.5 -1.2 -9.6"/>
  <worldbody>
    <body name="mount" pos="0.1 -0.2 0.3" quat="0.9 0.1 -0.3 0.2">
      <body name="link1" pos="0 0 0.2" euler="0.3 -0.2 0.5">
        <inertial pos="0.02 0.01 0.1" quat="0.8 0.2 0.1 -0.3" mass="2.5" diaginertia="0.03 0.025 0.01"/>
        <joint name="j1" pos="0.05 -0.03 0.02" axis="0.3 -0.5 0.8" armature="0.2" damping="0.7" range="-2 2"/>
        <body name="link2" pos="0.3 0.05 0.1" quat="0.7 -0.1 0.7 0.1">
          <inertial pos="0.1 0 0.02" mass="1.5" fullinertia="0.02 0.015 0.01 0.001 -0.002 0.0005"/>
          <joint name="j2" type="slide" pos="0.1 0.2 -0.1" axis="1 1 0.2" armature="0.5" damping="2"/>
          <body name="bracket" pos="0.05 0.1 0" euler="0.4 0 -0.3">
            <inertial pos="0 0.03 0" mass="0.4" diaginertia="0.001 0.002 0.0015"/>
            <body name="link3" pos="0.2 0 0">
              <inertial pos="0.05 0.02 -0.01" mass="0.8" diaginertia="0.004 0.005 0.003"/>
              <joint name="j3" pos="-0.04 0.02 0.06" axis="0 1 0" armature="0.05" damping="0.1"/>
              <body name="flange" pos="0.1 0 0"/>
            </body>
          </body>
        </body>
      </body>
      <body name="side" pos="0 0.3 0">
        <inertial pos="0 0 0.05" mass="1" diaginertia="0.01 0.01 0.005"/>
        <joint name="j4" pos="0.01 0 0" axis="0 0 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" joint="j1" gear="50" ctrlrange="-2 2"/>
    <general name="s2" joint="j2" forcerange="-30 40" gainprm="100" biastype="affine" biasprm="0 -100 -10"/>
  </actuator>
</mujoco>
)";

class Mjcf : public TempDirTest {
 protected:
  Mjcf() : TempDirTest("sltune_mjcf_test_") {}

  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    WriteFile(path, text);
    return path;
  }

  /// The URDF `rel` converted to MJCF by MuJoCo (without its visuals and collisions, whose
  /// meshes are not shipped).
  std::string Converted(const std::string& rel) const {
    const std::string text = std::regex_replace(
        ReadFile(source_path(rel)), std::regex("<(visual|collision)[\\s\\S]*?</\\1>"), "");
    const std::string urdf = Write("robot.urdf", text), mjcf = Write("robot.xml", "");
    char error[1000] = "";
    mjModel* m = mj_loadXML(urdf.c_str(), nullptr, error, sizeof error);
    EXPECT_NE(m, nullptr) << error;
    if (m == nullptr) return mjcf;
    EXPECT_EQ(mj_saveLastXML(mjcf.c_str(), m, error, sizeof error), 1) << error;
    mj_deleteModel(m);
    return mjcf;
  }

  /// At 20 random states, sltune's M(q) and F(q, q') of the file's tree equal MuJoCo's
  /// mj_fullM and qfrc_bias - qfrc_passive (its damping; the files have no springs or friction
  /// loss) to 1e-10 of their size.
  static void ExpectMujocosDynamics(const std::string& path) {
    SCOPED_TRACE(path);
    const auto tree = io::load_mjcf(path);
    char error[1000] = "";
    mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    ASSERT_NE(m, nullptr) << error;
    mjData* d = mj_makeData(m);
    ASSERT_EQ(m->nv, tree->dof());
    std::vector<int> dof;  // sltune joint -> MuJoCo dof
    for (const std::string& j : tree->joints)
      dof.push_back(m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, j.c_str())]);
    const int nv = m->nv;
    AtRandomStates(io::urdf_plant(tree, tree->nominal), 3,
                   [&](const auto& q, const auto& qd, const auto& M, const auto& F) {
                     for (int i = 0; i < nv; ++i) {
                       d->qpos[m->jnt_qposadr[m->dof_jntid[dof[i]]]] = q(i);
                       d->qvel[dof[i]] = qd(i);
                     }
                     mj_forward(m, d);
                     std::vector<mjtNum> full(static_cast<size_t>(nv * nv));
                     mj_fullM(m, full.data(), d->qM);
                     Eigen::MatrixXd M_mj(nv, nv);
                     VecX<double> F_mj(nv);
                     for (int a = 0; a < nv; ++a) {
                       F_mj(a) = d->qfrc_bias[dof[a]] - d->qfrc_passive[dof[a]];
                       for (int b = 0; b < nv; ++b) M_mj(a, b) = full[dof[a] * nv + dof[b]];
                     }
                     EXPECT_LE((M_mj - M).cwiseAbs().maxCoeff(), 1e-10 * M.cwiseAbs().maxCoeff());
                     EXPECT_LE((F_mj - F).cwiseAbs().maxCoeff(),
                               1e-10 * std::max(1.0, F.cwiseAbs().maxCoeff()));
                   });
    mj_deleteData(d);
    mj_deleteModel(m);
  }
};

TEST_F(Mjcf, AnObliqueTreeHasMujocosDynamics) { ExpectMujocosDynamics(Write("a.xml", kOblique)); }

TEST_F(Mjcf, EveryShippedUrdfAsMjcfHasMujocosDynamics) {
  for (const char* rel : {"robots/ppr.urdf", "robots/arm2.urdf", "robots/ur5e.urdf",
                          "robots/panda.urdf", "robots/iiwa14.urdf"})
    ExpectMujocosDynamics(Converted(rel));
}

// What the file says, read as the file says it: the coordinates in MuJoCo's order, the links by
// body name (a welded body with mass is a link of the moving body it hangs on), the limits, an
// effort from a motor's gear x ctrlrange and from a servo's force range (the smaller bound), the
// armature and damping as parameters, and the MJCF's gravity.
TEST_F(Mjcf, ReadsTheTreeAsTheFileWritesIt) {
  const auto m = io::load_mjcf(Write("a.xml", kOblique));
  EXPECT_EQ(m->joints, (std::vector<std::string>{"j1", "j2", "j3", "j4"}));
  EXPECT_TRUE(m->mjcf);
  EXPECT_TRUE(m->bodies[1].prismatic);
  EXPECT_EQ(m->bodies[2].parent, 1);
  EXPECT_EQ(m->bodies[3].parent, -1);
  EXPECT_EQ(m->frames.at("bracket").body, 1);
  EXPECT_EQ(m->frames.at("mount").body, -1);
  EXPECT_TRUE(m->limits[0].bounded);
  EXPECT_DOUBLE_EQ(m->limits[0].lower, -2);
  EXPECT_DOUBLE_EQ(m->limits[0].upper, 2);
  EXPECT_FALSE(m->limits[2].bounded);
  EXPECT_DOUBLE_EQ(m->limits[0].effort, 100);  // gear 50 x ctrlrange 2
  EXPECT_DOUBLE_EQ(m->limits[1].effort, 30);   // forcerange -30 40
  EXPECT_DOUBLE_EQ(m->limits[2].effort, 0);
  auto value = [&](const std::string& name) {
    const auto at = std::find(m->param_names.begin(), m->param_names.end(), name);
    EXPECT_NE(at, m->param_names.end()) << name;
    return at == m->param_names.end() ? NAN : m->nominal[at - m->param_names.begin()];
  };
  EXPECT_DOUBLE_EQ(value("links.bracket.mass"), 0.4);
  EXPECT_DOUBLE_EQ(value("links.link2.com.x"), 0.1);
  EXPECT_DOUBLE_EQ(value("joints.j2.armature"), 0.5);
  EXPECT_DOUBLE_EQ(value("joints.j1.viscous"), 0.7);
  EXPECT_DOUBLE_EQ(value("joints.j1.coulomb"), 0);
  EXPECT_EQ(m->gravity, (Vec<double, 3>{0.5, -1.2, -9.6}));
}

// The shipped robots/ur5e.xml is robots/ur5e.urdf's arm: its M(q) is the URDF's plus the
// MJCF's armature on the diagonal, its F(q, q') the URDF's plus the damping; its efforts are
// the URDF's, from the servos' force ranges.
TEST_F(Mjcf, TheShippedUr5eIsTheUrdfsArm) {
  const auto mjcf = io::load_mjcf(source_path("robots/ur5e.xml"));
  const auto urdf = io::load_urdf(source_path("robots/ur5e.urdf"));
  ASSERT_EQ(mjcf->joints, urdf->joints);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(mjcf->limits[i].effort, urdf->limits[i].effort);
    EXPECT_DOUBLE_EQ(mjcf->limits[i].lower, urdf->limits[i].lower);
    EXPECT_DOUBLE_EQ(mjcf->limits[i].upper, urdf->limits[i].upper);
  }
  model::UrdfRobotT<6> a{mjcf, mjcf->nominal}, b{urdf, urdf->nominal};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), speed(-2, 2);
  for (int trial = 0; trial < 20; ++trial) {
    Vec<double, 6> q, qd;
    for (int i = 0; i < 6; ++i) {
      q(i) = angle(rng);
      qd(i) = speed(rng);
    }
    Mat<double, 6> Ma, Mb;
    Vec<double, 6> Fa, Fb;
    a.dynamics(a.config(q), qd, Ma, Fa);
    b.dynamics(b.config(q), qd, Mb, Fb);
    Vec<double, 6> armature, damping;
    armature << 0.1, 0.1, 0.1, 0.1, 0.1, 0.1;
    damping << 1, 1, 1, 0.1, 0.1, 0.1;
    EXPECT_LE((Ma - Mb - Mat<double, 6>(armature.asDiagonal())).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((Fa - Fb - damping.cwiseProduct(qd)).cwiseAbs().maxCoeff(), 1e-10);
  }
}

// A problem names the MJCF plant as it names a URDF's (model: mjcf), and its gain file records
// the MJCF and its hash, from which load_controller builds the controller again.
TEST_F(Mjcf, AProblemAndItsGainFileNameTheMjcf) {
  const sim::Problem p = io::load_problem(source_path("problems/ur5e_mjcf.yaml"));
  EXPECT_EQ(p.coordinates().front(), "shoulder_pan_joint");
  const auto meta = io::deployment_metadata(p, {sim::Mode::kSampled});
  EXPECT_EQ(meta.count("urdf"), 0u);
  ASSERT_EQ(meta.count("mjcf"), 1u);
  EXPECT_NE(meta.at("mjcf").find("ur5e.xml"), std::string::npos);
  EXPECT_EQ(meta.count("mjcf_sha256"), 1u);
  EXPECT_EQ(p.settings.loop.saturation, (std::vector<double>{150, 150, 150, 28, 28, 28}));
}

// Each construct the tree cannot be is refused in one line naming the file and the element.
TEST_F(Mjcf, RefusesWhatTheTreeCannotBe) {
  auto refuses_text = [&](const std::string& text, const std::vector<std::string>& phrases) {
    SCOPED_TRACE(text);
    ASSERT_NE(text, kOblique);
    const std::string path = Write("bad.xml", text);
    std::vector<std::string> all = phrases;
    all.push_back(path);
    EXPECT_TRUE(ThrowsConfigError([&] { io::load_mjcf(path); }, all));
  };
  auto refuses = [&](const std::string& from, const std::string& to,
                     const std::vector<std::string>& phrases) {
    refuses_text(Replace(kOblique, from, to), phrases);
  };
  const std::string j4 = R"(<joint name="j4" pos="0.01 0 0" axis="0 0 1"/>)";
  refuses("<worldbody>",
          R"(<worldbody><body name="part"><freejoint name="f"/>
            <inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/></body>)",
          {"joint 'f' is a free joint", "expected hinge or slide"});
  refuses(j4, R"(<joint name="j4" type="ball"/>)", {"joint 'j4' is a ball joint"});
  refuses(j4, j4 + R"(<joint name="j5" axis="1 0 0"/>)",
          {"body 'side' has 2 joints", "expected at most one per body"});
  refuses(j4, R"(<joint name="j4" axis="0 0 1" stiffness="5"/>)",
          {"joint 'j4' has a spring", "stiffness 5"});
  refuses(j4, R"(<joint name="j4" axis="0 0 1" ref="0.3"/>)",
          {"joint 'j4' has a reference position", "expected ref 0"});
  refuses(j4, R"(<joint axis="0 0 1"/>)", {"the joint of body 'side' has no name"});
  refuses(R"(<body name="side" pos="0 0.3 0">)", R"(<body pos="0 0.3 0">)",
          {"a body under 'mount' has no name"});
  refuses("  <actuator>",
          R"(  <tendon><fixed name="t1"><joint joint="j1" coef="1"/></fixed></tendon>
  <actuator>)",
          {"tendon 't1'", "expected no tendons"});
  refuses("  <actuator>", R"(  <equality><joint name="e1" joint1="j1" joint2="j3"/></equality>
  <actuator>)",
          {"equality constraint 'e1'"});
  refuses(R"(<motor name="m1" joint="j1")",
          R"(<motor name="m0" joint="j2"/><motor name="m1" joint="j2")",
          {"actuator 'm1' is a second actuator on joint 'j2'"});
  refuses_text(Replace(Replace(kOblique, R"(<body name="flange" pos="0.1 0 0"/>)",
                               R"(<body name="flange" pos="0.1 0 0"><site name="s"/></body>)"),
                       R"(<motor name="m1" joint="j1")", R"(<motor name="m1" site="s")"),
               {"actuator 'm1' drives a tendon, site or body", "expected actuators on joints"});
  refuses(R"(<body name="side" pos="0 0.3 0">)",
          R"(<body name="side" pos="0 0.3 0"><body name="hidden">)",
          {"MuJoCo:"});  // not well-formed: MuJoCo's own message
  // MuJoCo takes a body of 1e-14 kg m^2; its M(q) is singular to 1e-12 of its size.
  refuses(R"(mass="1" diaginertia="0.01 0.01 0.005")",
          R"(mass="1" diaginertia="1e-14 1e-14 1e-14")",
          {"the body moved by joint 'j4' has a rotational inertia that is not positive definite",
           "expected every moving body to have inertia"});
  std::string chain;
  for (int k = 5; k <= 8; ++k)
    chain += "<body name=\"b" + std::to_string(k) +
             "\" pos=\"0 0 0.1\"><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"0.1 0.1 0.1\"/>"
             "<joint name=\"j" +
             std::to_string(k) + "\" axis=\"1 0 0\"/>";
  for (int k = 5; k <= 8; ++k) chain += "</body>";
  refuses(j4, j4 + chain, {"8 joints; expected at most 7"});
}

TEST_F(Mjcf, RefusesAPayloadOnABodyItHasNot) {
  io::UrdfSettings s;
  s.payload_link = "flang";
  EXPECT_TRUE(ThrowsConfigError([&] { io::load_mjcf(Write("a.xml", kOblique), s); },
                                {"no link 'flang' for the payload", "flange"}));
  s.payload_link = "mount";
  EXPECT_TRUE(ThrowsConfigError([&] { io::load_mjcf(Write("a.xml", kOblique), s); },
                                {"the payload link 'mount' is fixed to the base"}));
}

#endif

}  // namespace
}  // namespace sltune::test

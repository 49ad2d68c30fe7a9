// URDF plants: the PPR robot and the two-link arm from their URDFs reproduce the closed-form
// plants in every logged signal; a 6-axis arm conserves energy without control and damping;
// M(q) > 0 for any parameters within the domains (InertiaCheck::kDomains); every URDF the
// plant cannot be is refused with one line naming the file. KDL's agreement: urdf_kdl_test.cpp.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "../cli/cli_util.hpp"
#include "../test_util.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/urdf_file.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/problem.hpp"

namespace {

using namespace sltune;
using test::source_path;

/// Largest difference of two traces, each column relative to its largest magnitude in `a`.
double trace_difference(const sim::Trace& a, const sim::Trace& b) {
  EXPECT_EQ(a.used, b.used);
  double worst = 0;
  for (int c = 0; c < a.rows.cols(); ++c) {
    const double scale = std::max(a.rows.col(c).head(a.used).cwiseAbs().maxCoeff(), 1e-300);
    for (int k = 0; k < std::min(a.used, b.used); ++k)
      worst = std::max(worst, std::abs(a.rows(k, c) - b.rows(k, c)) / scale);
  }
  return worst;
}

void expect_same_runs(const std::string& closed_form, const std::string& urdf) {
  const sim::Problem a = io::load_problem(source_path(closed_form));
  const sim::Problem b = io::load_problem(source_path(urdf));
  ASSERT_EQ(a.coordinates(), b.coordinates());
  ASSERT_EQ(a.cases.size(), b.cases.size());
  for (size_t c = 0; c < a.cases.size(); ++c)
    for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      sim::Trace ta(0, 0), tb(0, 0);
      const auto ra = sim::simulate(a, a.cases[c], a.cases[c].design, mode, &ta);
      const auto rb = sim::simulate(b, b.cases[c], b.cases[c].design, mode, &tb);
      EXPECT_EQ(ra.diverged, rb.diverged);
      EXPECT_LE(trace_difference(ta, tb), 1e-10) << a.cases[c].name << " " << sim::to_string(mode);
    }
}

TEST(UrdfPlant, PprFromItsUrdfIsTheClosedFormPlant) {
  expect_same_runs("problems/ppr_paper.yaml", "problems/ppr_paper_urdf.yaml");
}

TEST(UrdfPlant, TwoLinkArmFromItsUrdfIsTheClosedFormPlant) {
  expect_same_runs("problems/arm2_demo.yaml", "problems/arm2_urdf.yaml");
}

using Ur5e = model::UrdfRobotT<6>;

Ur5e ur5e() {
  const auto m = io::load_urdf(source_path("robots/ur5e.urdf"));
  return {m, m->nominal};
}

// Without control, friction and disturbance, T + U is constant; RK4's error in it falls as h^4.
TEST(UrdfPlant, SixAxisArmConservesEnergyWithoutControl) {
  const Ur5e arm = ur5e();
  const Vec<double, 6> zero = Vec<double, 6>::Zero();
  auto drift = [&](double h) {
    Vec<double, 12> z;
    z << 0.3, -1.2, 1.0, -0.4, 0.8, 0.2, 1.0, -0.5, 0.8, 1.5, -1.0, 2.0;
    auto energy = [&](const Vec<double, 12>& s) {
      const Vec<double, 6> q = s.head<6>(), qd = s.tail<6>();
      return model::kinetic_energy(arm, q, qd) + arm.potential(q);
    };
    auto f = [&](const Vec<double, 12>& s) {
      Vec<double, 12> ds;
      ds << s.tail<6>(), model::acceleration(arm, Vec<double, 6>(s.head<6>()),
                                             Vec<double, 6>(s.tail<6>()), zero, zero);
      return ds;
    };
    const double e0 = energy(z);
    double worst = 0;
    for (int k = 0; k < static_cast<int>(std::lround(2.0 / h)); ++k) {
      const Vec<double, 12> k1 = f(z), k2 = f(z + 0.5 * h * k1), k3 = f(z + 0.5 * h * k2),
                            k4 = f(z + h * k3);
      z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      worst = std::max(worst, std::abs(energy(z) - e0));
    }
    return worst / std::abs(e0);
  };
  const double coarse = drift(1e-3), fine = drift(5e-4);
  EXPECT_LT(fine, 1e-7);
  // Halving h divides a fourth-order error by 16.
  EXPECT_NEAR(std::log2(coarse / fine), 4.0, 0.5) << coarse << ", " << fine;
}

// The tuner's gradients: Jets through the fast rollout of the 6-axis arm (its RNEA, CRBA and
// LDL^T solve) equal central finite differences of the double rollout.
TEST(UrdfPlant, SixAxisRolloutGradientMatchesFiniteDifferences) {
  sim::Problem p = io::load_problem(source_path("problems/ur5e_robust.yaml"));
  p.settings.steps = 200;  // 2 s
  const sim::Scenario& sc = p.cases[p.find_case("pick_place")];
  const auto& truth = std::get<Ur5e>(p.truth);
  const auto& nominal = std::get<Ur5e>(p.nominal);
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    sim::SimSettings set = p.settings;
    set.mode = mode;
    const sim::CaseGrid grid = sim::make_grid(sc, set);
    const control::Design<double> d = sc.design;
    control::Design<sim::Jet8> dj = d.cast<sim::Jet8>();
    for (int i = 0; i < 7; ++i) dj[i].v[i] = 1.0;
    auto ise = [&](const auto& r) { return r.whole.ise.sum(); };
    const auto rj = sim::rollout_fast(truth, nominal, sc, grid, set, dj);
    ASSERT_FALSE(rj.diverged);
    EXPECT_NEAR(ise(rj).a, ise(sim::rollout_fast(truth, nominal, sc, grid, set, d)),
                1e-12 * ise(rj).a);
    for (int k = 0; k < 7; ++k) {
      const double hk = 1e-6 * std::max(1.0, std::abs(d[k]));
      control::Design<double> dp = d, dm = d;
      dp[k] += hk;
      dm[k] -= hk;
      const double fd = (ise(sim::rollout_fast(truth, nominal, sc, grid, set, dp)) -
                         ise(sim::rollout_fast(truth, nominal, sc, grid, set, dm))) /
                        (2 * hk);
      EXPECT_NEAR(ise(rj).v[k], fd, 1e-5 * std::abs(fd) + 1e-9)
          << control::Design<double>::kNames[k] << " " << sim::to_string(mode);
    }
  }
}

// InertiaCheck::kDomains: parameters anywhere in their domains, however extreme, give M > 0.
TEST(UrdfPlant, InertiaIsPositiveDefiniteForAnyParametersInTheirDomains) {
  io::UrdfSettings with_payload;
  with_payload.payload_link = "tool0";
  const auto m = io::load_urdf(source_path("robots/ur5e.urdf"), with_payload);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Ur5e arm{m, m->nominal};
    for (size_t i = 0; i < arm.p.size(); ++i) {
      const double x = std::pow(10.0, -6 + 7 * U(rng));  // 1e-6 .. 10
      switch (m->params[i].domain) {
        case model::Domain::kPositive:
          arm.p[i] = x;
          break;
        case model::Domain::kNonNegative:
          arm.p[i] = U(rng) < 0.3 ? 0.0 : x;
          break;
        case model::Domain::kAny:
          arm.p[i] = 2 * U(rng) - 1;
          break;
      }
    }
    Vec<double, 6> q;
    for (int i = 0; i < 6; ++i) q(i) = -M_PI + 2 * M_PI * U(rng);
    Mat<double, 6> M;
    Vec<double, 6> F;
    arm.dynamics(q, Vec<double, 6>::Zero().eval(), M, F);
    EXPECT_EQ((Eigen::LLT<Mat<double, 6>>(M).info()), Eigen::Success) << "trial " << trial;
  }
}

// A payload point mass at the tool weighs exactly what the same mass merged into wrist_3 does.
TEST(UrdfPlant, PayloadIsAPointMassOnItsLink) {
  io::UrdfSettings s;
  s.payload_link = "tool0";
  const auto m = io::load_urdf(source_path("robots/ur5e.urdf"), s);
  Ur5e with{m, m->nominal}, merged{m, m->nominal};
  const int wrist3 = 5 * 5;  // links: shoulder .. wrist_3, each 5 parameters
  ASSERT_EQ(m->param_names[wrist3], "links.wrist_3_link.mass");
  ASSERT_EQ(m->param_names[m->payload_index()], "payload.mass");
  with.p[m->payload_index()] = 2.0;
  with.p[m->payload_index() + 3] = 0.1;  // 10 cm out along the flange's z
  // Merged: wrist_3's mass grows by 2 kg and its centre of mass moves to the joint one (tool0
  // is wrist_3's frame).
  const double m3 = merged.p[wrist3];
  merged.p[wrist3] = m3 + 2.0;
  for (int i = 0; i < 3; ++i) merged.p[wrist3 + 1 + i] *= m3 / (m3 + 2);
  merged.p[wrist3 + 3] += 2.0 * 0.1 / (m3 + 2);
  Vec<double, 6> q;
  q << 0.1, -0.7, 1.2, 0.3, -0.4, 0.9;
  Mat<double, 6> M;
  Vec<double, 6> ga, gb;  // gravity torques: they see only masses and centres of mass
  with.dynamics(q, Vec<double, 6>::Zero().eval(), M, ga);
  merged.dynamics(q, Vec<double, 6>::Zero().eval(), M, gb);
  EXPECT_LE((ga - gb).cwiseAbs().maxCoeff(), 1e-12 * gb.cwiseAbs().maxCoeff());
  EXPECT_GT((ga - Ur5e{m, m->nominal}.inverse_dynamics(Ur5e{m, m->nominal}.config(q),
                                                       Vec<double, 6>::Zero().eval(),
                                                       Vec<double, 6>::Zero().eval()))
                .cwiseAbs()
                .maxCoeff(),
            1.0)
      << "2 kg at the tool changes no gravity torque by 1 N m: the payload is not there";
}

class UrdfFile : public test::CliTest {
 protected:
  UrdfFile() : CliTest("sltune_urdf_") {}

  /// A URDF with one moving link after the base; `extra` is spliced in before </robot>.
  std::string Robot(const std::string& joint_type, const std::string& extra = "",
                    const std::string& axis = "0 0 1") const {
    return R"(<robot name="r"><link name="base"/>
<joint name="j1" type=")" +
           joint_type + R"("><parent link="base"/><child link="a"/>
<axis xyz=")" +
           axis + R"("/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
<link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
)" + extra +
           "</robot>\n";
  }

  void ExpectRefused(const std::string& urdf, const std::string& message) {
    const std::string path = Write("robot.urdf", urdf);
    try {
      io::load_urdf(path);
      ADD_FAILURE() << "accepted; expected: " << message;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ":", 0), 0u) << what;
      EXPECT_NE(what.find(message), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
};

// A plant is of a compile-time size, 7 joints at most: an eighth is refused at the file.
TEST_F(UrdfFile, MoreJointsThanAPlantHas) {
  std::string chain = R"(<robot name="r"><link name="l0"/>)";
  for (int i = 1; i <= 8; ++i)
    chain += "<joint name=\"j" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"l" +
             std::to_string(i - 1) + "\"/><child link=\"l" + std::to_string(i) +
             "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
             "velocity=\"1\"/></joint><link name=\"l" + std::to_string(i) +
             "\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" "
             "iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n";
  ExpectRefused(chain + "</robot>\n", "8 moving joints; expected at most 7");
}

TEST_F(UrdfFile, FloatingJoint) { ExpectRefused(Robot("floating"), "joint 'j1' is floating"); }
TEST_F(UrdfFile, PlanarJoint) { ExpectRefused(Robot("planar"), "joint 'j1' is planar"); }
TEST_F(UrdfFile, ZeroAxis) {
  ExpectRefused(Robot("revolute", "", "0 0 0"), "joint 'j1' has an axis of zero length");
}
TEST_F(UrdfFile, MimicJoint) {
  ExpectRefused(Robot("revolute", R"(<joint name="j2" type="revolute"><parent link="a"/>
<child link="b"/><mimic joint="j1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)"),
                "joint 'j2' is a mimic joint");
}
TEST_F(UrdfFile, MasslessLinkCarryingAMovingChild) {
  ExpectRefused(R"(<robot name="r"><link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<link name="a"/>
<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>)",
                "the body moved by joint 'j1' has no mass");
}
// A frame's placeholder <inertial> (mass 0, as many URDFs give their tool frames) is no link
// with parameters; the body it hangs on keeps its own.
TEST_F(UrdfFile, ZeroMassInertialIsNoInertia) {
  const std::string path =
      Write("robot.urdf", Robot("revolute", R"(<link name="tool"><inertial><mass value="0"/>
<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
<joint name="tool_fixed" type="fixed"><parent link="a"/><child link="tool"/></joint>)"));
  const auto m = io::load_urdf(path);
  ASSERT_EQ(m->links.size(), 1u);
  EXPECT_EQ(m->links[0].link, "a");
}

TEST_F(UrdfFile, InertiaBreakingTheTriangleInequality) {
  ExpectRefused(R"(<robot name="r"><link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>
</robot>)",
                "link 'a' has an inertia tensor with principal moments 1, 1, 3");
}
// Numbers no robot has, each refused at its <link> in words of its own: urdfdom drops an
// <inertial> it cannot read (inf, nan) to mass 0, and 1e300 kg overflowed the inertia check.
TEST_F(UrdfFile, LinkInertialNumbersOutOfRange) {
  struct Case {
    const char *from, *to, *message;
  };
  const char* mass = "<mass value=\"1\"/>";
  const Case cases[] = {
      {mass, "<mass value=\"inf\"/>",
       "link 'a' has mass inf; expected a finite mass in [0, 1e6] kg"},
      {mass, "<mass value=\"nan\"/>",
       "link 'a' has mass nan; expected a finite mass in [0, 1e6] kg"},
      {mass, "<mass value=\"1e300\"/>", "link 'a' has mass 1e+300; expected a finite mass"},
      {mass, "<mass value=\"-2\"/>", "link 'a' has mass -2; expected a finite mass"},
      {"iyz=\"0\"", "iyz=\"-inf\"",
       "link 'a' has inertia iyz -inf; expected finite components of magnitude at most 1e6 kg m^2"},
      {"izz=\"1\"", "izz=\"2e6\"", "link 'a' has inertia izz 2e+06; expected finite components"},
      {"<inertial>", "<inertial><origin xyz=\"0 nan 0.1\"/>",
       "link 'a' has an inertial origin xyz \"0 nan 0.1\"; expected finite numbers"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    ExpectRefused(test::Replace(Robot("revolute"), c.from, c.to),
                  std::string(":4:1: ") + c.message);
  }
}
// What urdfdom cannot read but recovers from with a default (a mass that is not a number, a
// joint origin of words) is refused with urdfdom's own words, not read as the default.
TEST_F(UrdfFile, ValuesUrdfdomRecoversFromAreRefused) {
  ExpectRefused(test::Replace(Robot("revolute"), "<mass value=\"1\"/>", "<mass value=\"abc\"/>"),
                "not a valid URDF");
  ExpectRefused(test::Replace(Robot("revolute"), "<axis", "<origin xyz=\"one two three\"/><axis"),
                "not a valid URDF");
}
// Drake's reflected rotor inertia: armature = drake:rotor_inertia x drake:gear_ratio^2 (the
// ratio 1 when absent), on joints.J.armature; refused at its element when it is not a number in
// [0, 1e6], names no moving joint, or comes twice.
TEST_F(UrdfFile, ArmatureFromDrakeTransmissions) {
  auto transmission = [](const std::string& joint, const std::string& actuator) {
    return "<transmission name=\"t_" + joint + "\"><joint name=\"" + joint + "\"/><actuator name=\"m\">" +
           actuator + "</actuator></transmission>\n";
  };
  const auto m = io::load_urdf(Write(
      "robot.urdf", Robot("revolute", transmission("j1", R"(<drake:rotor_inertia value="2e-5"/>
<drake:gear_ratio value="100"/>)"))));
  const auto at = std::find(m->param_names.begin(), m->param_names.end(), "joints.j1.armature");
  ASSERT_NE(at, m->param_names.end());
  EXPECT_NEAR(m->nominal[at - m->param_names.begin()], 2e-5 * 100 * 100, 1e-15);
  EXPECT_EQ(m->params[at - m->param_names.begin()].unit, "kg m^2");
  const auto plain = io::load_urdf(Write(
      "robot.urdf", Robot("revolute", transmission("j1", R"(<drake:rotor_inertia value="0.3"/>)"))));
  EXPECT_EQ(plain->nominal[at - m->param_names.begin()], 0.3);
  ExpectRefused(Robot("revolute", transmission("j1", R"(<drake:gear_ratio value="-3"/>)")),
                ":5:");  // the element's line
  ExpectRefused(Robot("revolute", transmission("j1", R"(<drake:rotor_inertia value="x"/>)")),
                "expected value=\"X\" with X a number in [0, 1e6]");
  ExpectRefused(Robot("revolute", transmission("j9", R"(<drake:rotor_inertia value="1"/>)")),
                "names joint 'j9'; expected a revolute, continuous or prismatic joint");
  ExpectRefused(Robot("revolute", transmission("j1", R"(<drake:rotor_inertia value="1"/>)") +
                                      transmission("j1", R"(<drake:rotor_inertia value="1"/>)")),
                "a second <transmission>");
}
// Gaz et al.'s sigmoid friction (robots/panda.urdf): phi1 / (1 + e^(-phi2 (v + phi3))) -
// phi1 / (1 + e^(-phi2 phi3)). Zero at rest, phi1 (1 - s) and -phi1 s at speed (s the sigmoid
// at rest), slope phi1 phi2 s (1 - s) there (through ceres::Jet), the paper's values on the
// joints' parameters; a URDF without the law has none of its parameters; a bad attribute is
// refused at its element.
TEST_F(UrdfFile, SigmoidFrictionLaw) {
  const auto m = io::load_urdf(source_path("robots/panda.urdf"));
  ASSERT_TRUE(m->sigmoid_friction);
  const int at = m->sigmoid_index();
  EXPECT_EQ(m->param_names[at], "joints.panda_joint1.sigmoid_amplitude");
  EXPECT_EQ(m->param_names[at + 20], "joints.panda_joint7.sigmoid_offset");
  EXPECT_EQ(m->params[at + 1].unit, "s/rad");
  EXPECT_EQ(m->nominal[at + 15], 0.30301);  // joint 6's phi1 as published
  EXPECT_EQ(m->nominal[at + 17], -0.021047);
  std::vector<double> p(m->nominal.size(), 0.0);  // no viscous or Coulomb friction
  std::copy(m->nominal.begin() + at, m->nominal.end(), p.begin() + at);
  const model::UrdfRobotT<7> arm{m, p};
  using V = Vec<double, 7>;
  const V rest = arm.friction(V::Zero().eval());
  EXPECT_EQ(rest.cwiseAbs().maxCoeff(), 0.0);
  const V fast = arm.friction(V::Constant(1e3).eval()), back = arm.friction(V::Constant(-1e3).eval());
  using J = ceres::Jet<double, 1>;
  Vec<J, 7> v;
  for (int i = 0; i < 7; ++i) v(i) = J(0.4 * (i - 3), 0);
  const Vec<J, 7> f = arm.friction(v);
  for (int i = 0; i < 7; ++i) {
    const double a = p[at + 3 * i], b = p[at + 3 * i + 1], c = p[at + 3 * i + 2];
    const double s = 1 / (1 + std::exp(-b * c));
    EXPECT_NEAR(fast(i), a * (1 - s), 1e-12);
    EXPECT_NEAR(back(i), -a * s, 1e-12);
    const double x = v(i).a, sx = 1 / (1 + std::exp(-b * (x + c)));
    EXPECT_NEAR(f(i).a, a * sx - a * s, 1e-14);
    EXPECT_NEAR(f(i).v[0], a * b * sx * (1 - sx), 1e-13);
  }
  const auto ur5e = io::load_urdf(source_path("robots/ur5e.urdf"));
  EXPECT_FALSE(ur5e->sigmoid_friction);
  EXPECT_EQ(static_cast<int>(ur5e->nominal.size()), ur5e->sigmoid_index());
  auto with = [&](const std::string& element) {
    return test::Replace(Robot("revolute"), "</joint>", element + "</joint>");
  };
  EXPECT_TRUE(io::load_urdf(Write("robot.urdf", with(R"(<sltune:sigmoid_friction amplitude="1" slope="2" offset="-0.1"/>)")))->sigmoid_friction);
  ExpectRefused(with(R"(<sltune:sigmoid_friction amplitude="-1" slope="2" offset="0"/>)"),
                ":3:");  // the element's line
  ExpectRefused(with(R"(<sltune:sigmoid_friction amplitude="1" offset="0"/>)"),
                "has slope=''; expected a number in [0, 1e6]");
}
// The bounds hold: 1e6 kg and 1e6 kg m^2 are read.
TEST_F(UrdfFile, LinkAtTheBoundsIsRead) {
  std::string urdf =
      test::Replace(Robot("revolute"), "<mass value=\"1\"/>", "<mass value=\"1e6\"/>");
  for (const char* i : {"ixx", "iyy", "izz"})
    urdf = test::Replace(urdf, std::string(i) + "=\"1\"", std::string(i) + "=\"1e6\"");
  const auto m = io::load_urdf(Write("robot.urdf", urdf));
  EXPECT_EQ(m->nominal[0], 1e6);
}
TEST_F(UrdfFile, SecondRoot) {
  ExpectRefused(Robot("revolute", R"(<link name="other"/>)"), "not a valid URDF");
}
TEST_F(UrdfFile, Cycle) {
  ExpectRefused(Robot("revolute", R"(<joint name="j2" type="revolute"><parent link="a"/>
<child link="base"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)"),
                "' is on a cycle of joints; expected a tree");
}
TEST_F(UrdfFile, LinkWithTwoParents) {
  ExpectRefused(Robot("revolute", R"(<joint name="j2" type="revolute"><parent link="base"/>
<child link="a"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)"),
                ":5:1: link 'a' is the child of a second joint; expected a tree");
}
// TinyXML, urdfdom's parser, gives the position of an XML error.
TEST_F(UrdfFile, NotXml) {
  ExpectRefused("<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"a\"\n</robot>\n",
                ":4:1: not well-formed XML: ");  // where the tag should have closed
}

// From the CLI: one line naming the URDF, exit code 2, nothing written.
TEST_F(UrdfFile, CliExitsTwoWithOneLine) {
  const std::string urdf = Write("robot.urdf", Robot("floating"));
  const std::string problem =
      test::Replace(test::ReadFile(source_path("problems/ppr_paper_urdf.yaml")),
                    "file: ../robots/ppr.urdf", "file: robot.urdf");
  const std::string path = Write("p.yaml", problem);
  const test::RunResult r =
      Run("simulate " + test::Quote(path) + " --out " + test::Quote((dir_ / "out").string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(test::OneErrorLine(r.err, urdf + ":2:1: joint 'j1' is floating"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
}

class UrdfCli : public test::CliTest {
 protected:
  UrdfCli() : CliTest("sltune_urdf_cli_") {}
};

// The 6-axis arm through the CLI as a user runs it: check, tune (a few evaluations), compare.
// Under the sanitizer the problem keeps its shape with a few arms per set (its verdict and
// compare over 256 arms took 9 minutes there).
TEST_F(UrdfCli, SixAxisArmChecksTunesAndCompares) {
  std::string problem = "problems/ur5e_robust.yaml";
  if (test::kSanitized) {
    std::string text = test::ReadFile(source_path(problem));
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"file: ../robots/ur5e.urdf",
                                              "file: " + source_path("robots/ur5e.urdf")},
          {"count: 48, seed: 1", "count: 3, seed: 1"},
          {"count: 128, seed: 5", "count: 4, seed: 5"},
          {"count: 256, seed: 2", "count: 6, seed: 2"}})
      text = test::Replace(text, from, to);
    problem = Write("ur5e_small.yaml", text);
  }
  const std::string out = (dir_ / "tune").string();
  const test::RunResult check = Run("check " + test::Quote(problem));
  EXPECT_EQ(check.code, 0) << check.err;
  const test::RunResult tune =
      Run("tune " + test::Quote(problem) + " --max-evals 6 --restarts 1 --out " + test::Quote(out));
  ASSERT_EQ(tune.code, 0) << tune.err;
  const sim::Problem p = io::load_problem(problem[0] == '/' ? problem : source_path(problem));
  EXPECT_NO_THROW(io::load_gains(out + "/gains.yaml", p));
  const std::string compare = "compare " + test::Quote(problem) + " --gains " +
                              test::Quote(out + "/gains.yaml") + " --paper";
  const test::RunResult cmp = Run(compare + " --tables");
  EXPECT_EQ(cmp.code, 0) << cmp.err;
  EXPECT_NE(cmp.out.find("| track, sampled |"), std::string::npos) << cmp.out;
  EXPECT_NE(cmp.out.find("Adopt tune over problem gains"), std::string::npos) << cmp.out;
  // Without --tables: a line per plant set, then the same verdict, no table.
  const test::RunResult summary = Run(compare);
  EXPECT_EQ(summary.code, 0) << summary.err;
  EXPECT_NE(summary.out.find("tune against problem gains, validation set ("), std::string::npos)
      << summary.out;
  EXPECT_NE(summary.out.find("Adopt tune over problem gains"), std::string::npos) << summary.out;
  EXPECT_EQ(summary.out.find("| track, sampled |"), std::string::npos) << summary.out;
}

}  // namespace

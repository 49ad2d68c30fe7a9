// Joint limits (constraints.joint_limits: true): read from the URDF's <limit lower upper>; the
// constraint is the largest excursion past them over the joint's range, as read off the
// simulated trajectory; a tune keeps to them where the problem's own gains do not; compare
// reports the excursion and the verdict refuses a set that leaves them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "../test_util.hpp"
#include "ppr_hold_problem.hpp"
#include "sltune/error.hpp"
#include "sltune/eval/compare.hpp"
#include "sltune/eval/evaluator.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::test {
namespace {

// The PPR robot holding x = 1 with x limited to [-0.5, 1.03]: the problem's gains (k2d = 1.2,
// an underdamped error) overshoot x = 1 by more than 3 cm.
const std::string kProblem = PprHoldProblem("limits", "joint_limits: true");

constexpr double kLower = -0.5, kUpper = 1.03;

class JointLimits : public TempDirTest {
 protected:
  JointLimits() : TempDirTest("sltune_joint_limits_") {}

  void SetUp() override {
    TempDirTest::SetUp();
    std::string urdf = ReadFile(source_path("robots/ppr.urdf"));
    const std::string x_limit = R"(<limit lower="-10" upper="10" effort="1000" velocity="10"/>)";
    const size_t at = urdf.find(x_limit);  // the first joint's: x
    ASSERT_NE(at, std::string::npos);
    urdf.replace(at, x_limit.size(),
                 R"(<limit lower="-0.5" upper="1.03" effort="1000" velocity="10"/>)");
    Write("robot.urdf", urdf);
  }

  tune::TuneProblem Load(const std::string& text = kProblem) const {
    return io::load_tune_problem_text(text, (dir_ / "limits.yaml").string());
  }

  /// Coordinate i's excursion past [lo, up] on the true plant under `d`, read off the trace of
  /// the reference rollout.
  static double TraceExcursion(const sim::Problem& p, const control::Design<double>& d,
                               sim::Mode mode, int i, double lo, double up) {
    sim::Trace trace(0, 0);
    const auto r = sim::simulate(p, p.cases[0], d, mode, &trace);
    EXPECT_FALSE(r.diverged);
    const auto q = trace.rows.col(1 + i).head(trace.used);
    return std::max(q.maxCoeff() - up, lo - q.minCoeff());
  }

  static double Constraint(const eval::Evaluation& e, const std::string& name) {
    const auto it = std::find(e.constraint_names.begin(), e.constraint_names.end(), name);
    EXPECT_NE(it, e.constraint_names.end()) << name;
    return it == e.constraint_names.end() ? NAN : e.constraints[it - e.constraint_names.begin()];
  }
};

TEST_F(JointLimits, AreTheUrdfsLowerAndUpper) {
  const tune::TuneProblem p = Load();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(p.eval.constraints.joint_lower, (std::vector<double>{kLower, -10, -inf}));
  EXPECT_EQ(p.eval.constraints.joint_upper, (std::vector<double>{kUpper, 10, inf}));  // theta:
                                                                                      // continuous
}

// On the true plant, per mode: the x row is the trace's excursion over the range (> 0: the
// problem's gains overshoot), y's is inside (< 0), theta (continuous) has none; its gradient is
// the finite difference of its value.
TEST_F(JointLimits, ConstraintIsTheTrajectorysExcursionOverTheRange) {
  const tune::TuneProblem p = Load();
  const eval::Evaluator ev(p.sim, p.eval, {{p.sim.truth, 1.0, "true"}});
  const control::Design<double> d = p.sim.cases[0].design;
  const eval::Evaluation e = ev.evaluate(d, true);
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    const std::string m(sim::to_string(mode));
    SCOPED_TRACE(m);
    const double x = TraceExcursion(p.sim, d, mode, 0, kLower, kUpper) / (kUpper - kLower);
    EXPECT_GT(x, 0.01);
    EXPECT_NEAR(Constraint(e, "joint_limit:hold:" + m + ":x"), x, 1e-9);
    const double y = TraceExcursion(p.sim, d, mode, 1, -10, 10) / 20;
    EXPECT_LT(y, 0);
    EXPECT_NEAR(Constraint(e, "joint_limit:hold:" + m + ":y"), y, 1e-9);
  }
  EXPECT_EQ(std::count(e.constraint_names.begin(), e.constraint_names.end(),
                       "joint_limit:hold:continuous:theta"),
            0);
  const auto row = std::find(e.constraint_names.begin(), e.constraint_names.end(),
                             "joint_limit:hold:sampled:x") -
                   e.constraint_names.begin();
  ExpectGradientIsTheDifferenceQuotient(d, e.constraint_gradients[row], [&](const auto& x) {
    return ev.evaluate(x).constraints[row];
  });
}

// A tune with the constraint ends inside the limits on every training plant, as its own trace
// on the true plant shows; compare reports both sets' excursions and the verdict refuses the
// problem's gains for leaving them.
TEST_F(JointLimits, TuneKeepsToThemAndCompareRefusesASetThatLeavesThem) {
  const tune::TuneProblem p = Load();
  const tune::TuneResult r = tune::tune(p, p.options);
  ASSERT_EQ(r.designs.size(), 1u);
  ASSERT_TRUE(r.feasible()) << r.brief();
  const eval::Evaluator train(p.sim, p.eval, eval::training_plants(p.sim, p.eval.uncertainty));
  const eval::Evaluation e = train.evaluate(r.designs[0]);
  for (size_t k = 0; k < e.constraints.size(); ++k) {
    if (e.constraint_names[k].rfind("joint_limit:", 0) == 0) {
      EXPECT_LE(e.constraints[k], 1e-6) << e.constraint_names[k];
    }
  }
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled})
    EXPECT_LE(TraceExcursion(p.sim, r.designs[0], mode, 0, kLower, kUpper), 1e-5);

  const std::vector<eval::LabelledGains> sets{eval::problem_gains(p.sim), {"tune", r.designs}};
  const std::vector<eval::Comparison> cmps{
      eval::compare(p.sim, p.eval, sets, {{p.sim.truth, 1.0, "true"}}, "true plant", 1)};
  for (int m = 0; m < 2; ++m) {
    const sim::Mode mode = p.eval.objective.modes[m];
    const auto& own = cmps[0].at(0, 0, m).joint_excursion;
    ASSERT_EQ(own.size(), 3u);
    EXPECT_NEAR(own[0], TraceExcursion(p.sim, p.sim.cases[0].design, mode, 0, kLower, kUpper),
                1e-9);
    EXPECT_TRUE(std::isnan(own[2]));  // theta has no limits
    EXPECT_LE(cmps[0].at(1, 0, m).joint_excursion[0], 1e-5);
  }
  const eval::Adoption own = eval::adoption(cmps, 0, p.eval.constraints);
  EXPECT_FALSE(own.adopt);
  EXPECT_TRUE(std::any_of(own.reasons.begin(), own.reasons.end(), [](const std::string& s) {
    return s.find("leaves the limits of x by") != std::string::npos;
  }));
}

TEST_F(JointLimits, OnAPlantWithoutAUrdfAreRefused) {
  std::string text = Replace(kProblem, "  model: urdf\n  file: robot.urdf\n", "  model: ppr\n");
  text = Replace(text, "{links.link1.mass: 5, links.link2.mass: 10, links.link3.mass: 15}",
                 "{m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}\n  nominal: {m1: 4, m2: 8, m3: 12, J3: "
                 "1.7, l: 0.8}");
  text = Replace(text, "    links.link1.mass: {relative: 0.2}\n    links.link2.mass:",
                 "    m1: {relative: 0.2}\n    m2:");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_tune_problem_text(text, "bad.yaml"); }, "bad.yaml",
                                  PositionOf(text, "joint_limits: true", 14),
                                  {"joint_limits: true needs a plant read from a URDF"}));
}

}  // namespace
}  // namespace sltune::test

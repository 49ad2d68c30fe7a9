// Velocity limits (constraints.velocity_limits: true): read from the URDF's <limit velocity>; the
// constraint is the largest peak |q'| over the limit, minus 1, as read off the simulated
// trajectory; a tune keeps under them where the problem's own gains do not; compare reports the
// excess, the verdict refuses a set that exceeds them and verify's certificate counts the plants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../test_util.hpp"
#include "ppr_hold_problem.hpp"
#include "sltune/error.hpp"
#include "sltune/eval/compare.hpp"
#include "sltune/eval/evaluator.hpp"
#include "sltune/eval/verify.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::test {
namespace {

// The PPR robot from rest to x = 1 with the problem's gains (k2d = 1.2, an underdamped error).
const std::string kProblem = PprHoldProblem("speeds", "velocity_limits: true");

constexpr const char* kXLimit = R"(<limit lower="-10" upper="10" effort="1000" velocity="10"/>)";

class VelocityLimits : public TempDirTest {
 protected:
  VelocityLimits() : TempDirTest("sltune_velocity_limits_") {}

  void SetUp() override {
    TempDirTest::SetUp();
    urdf_ = ReadFile(source_path("robots/ppr.urdf"));
    ASSERT_NE(urdf_.find(kXLimit), std::string::npos);  // the first joint's: x
    // x's limit: 0.8 x the smallest of the problem's gains' peak |x'| in the two readings on the
    // true plant, with the URDF's own limits (10 m/s, far above it).
    Write("robot.urdf", urdf_);
    const tune::TuneProblem free = Load();
    limit_ =
        0.8 * std::min(PeakSpeed(free.sim, free.sim.cases[0].design, sim::Mode::kContinuous, 0),
                       PeakSpeed(free.sim, free.sim.cases[0].design, sim::Mode::kSampled, 0));
    char limit[128];
    std::snprintf(limit, sizeof limit,
                  R"(<limit lower="-10" upper="10" effort="1000" velocity="%.17g"/>)", limit_);
    std::string limited = urdf_;
    limited.replace(limited.find(kXLimit), std::string(kXLimit).size(), limit);
    Write("robot.urdf", limited);
  }

  tune::TuneProblem Load(const std::string& text = kProblem) const {
    return io::load_tune_problem_text(text, (dir_ / "speeds.yaml").string());
  }

  /// Coordinate i's largest |q'| on the true plant under `d`, read off the reference trace.
  static double PeakSpeed(const sim::Problem& p, const control::Design<double>& d, sim::Mode mode,
                          int i) {
    sim::Trace trace(0, 0);
    const auto r = sim::simulate(p, p.cases[0], d, mode, &trace);
    EXPECT_FALSE(r.diverged);
    return trace.rows.col(1 + p.dof() + i).head(trace.used).cwiseAbs().maxCoeff();
  }

  static double Constraint(const eval::Evaluation& e, const std::string& name) {
    const auto it = std::find(e.constraint_names.begin(), e.constraint_names.end(), name);
    EXPECT_NE(it, e.constraint_names.end()) << name;
    return it == e.constraint_names.end() ? NAN : e.constraints[it - e.constraint_names.begin()];
  }

  std::string urdf_;
  double limit_ = 0;
};

TEST_F(VelocityLimits, AreTheUrdfsVelocities) {
  const tune::TuneProblem p = Load();
  EXPECT_EQ(p.eval.constraints.velocity_limit, (std::vector<double>{limit_, 10, 0}));  // theta:
                                                                                       // none
}

// On the true plant, per mode: x's row is the trace's peak over the limit (0.8 of the smaller
// peak: > 0), y's under it, theta has none; the gradient is the difference quotient.
TEST_F(VelocityLimits, ConstraintIsTheTracesPeakSpeedOverTheLimit) {
  const tune::TuneProblem p = Load();
  const eval::Evaluator ev(p.sim, p.eval, {{p.sim.truth, 1.0, "true"}});
  const control::Design<double> d = p.sim.cases[0].design;
  const eval::Evaluation e = ev.evaluate(d, true);
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    const std::string m(sim::to_string(mode));
    SCOPED_TRACE(m);
    const double x = PeakSpeed(p.sim, d, mode, 0) / limit_ - 1;
    EXPECT_GE(x, 0.25 - 1e-12);
    EXPECT_NEAR(Constraint(e, "velocity_limit:hold:" + m + ":x"), x, 1e-9);
    const double y = PeakSpeed(p.sim, d, mode, 1) / 10 - 1;
    EXPECT_LT(y, 0);
    EXPECT_NEAR(Constraint(e, "velocity_limit:hold:" + m + ":y"), y, 1e-9);
  }
  EXPECT_EQ(std::count(e.constraint_names.begin(), e.constraint_names.end(),
                       "velocity_limit:hold:continuous:theta"),
            0);
  const auto row = std::find(e.constraint_names.begin(), e.constraint_names.end(),
                             "velocity_limit:hold:sampled:x") -
                   e.constraint_names.begin();
  ExpectGradientIsTheDifferenceQuotient(d, e.constraint_gradients[row], [&](const auto& x) {
    return ev.evaluate(x).constraints[row];
  });
}

// A tune with the constraint ends under the limit, as its own trace on the true plant shows;
// compare reports both sets' excess and the verdict refuses the problem's gains for it.
TEST_F(VelocityLimits, TuneKeepsUnderThemAndTheVerdictRefusesASetOverThem) {
  const tune::TuneProblem p = Load();
  const tune::TuneResult r = tune::tune(p, p.options);
  ASSERT_EQ(r.designs.size(), 1u);
  ASSERT_TRUE(r.feasible()) << r.brief();
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled})
    EXPECT_LE(PeakSpeed(p.sim, r.designs[0], mode, 0), limit_ * (1 + 1e-5));

  const std::vector<eval::LabelledGains> sets{eval::problem_gains(p.sim), {"tune", r.designs}};
  const std::vector<eval::Comparison> cmps{
      eval::compare(p.sim, p.eval, sets, {{p.sim.truth, 1.0, "true"}}, "true plant", 1)};
  for (int m = 0; m < 2; ++m) {
    const sim::Mode mode = p.eval.objective.modes[m];
    const eval::CompareCell& own = cmps[0].at(0, 0, m);
    ASSERT_EQ(own.speed_excess.size(), 3u);
    EXPECT_NEAR(own.speed_excess[0], PeakSpeed(p.sim, p.sim.cases[0].design, mode, 0) / limit_ - 1,
                1e-9);
    EXPECT_TRUE(std::isnan(own.speed_excess[2]));  // theta has no limit
    EXPECT_EQ(own.outside_limits, std::vector<char>{1});
    EXPECT_LE(cmps[0].at(1, 0, m).speed_excess[0], 1e-5);
  }
  const eval::Adoption own = eval::adoption(cmps, 0, p.eval.constraints);
  EXPECT_FALSE(own.adopt);
  EXPECT_TRUE(std::any_of(own.reasons.begin(), own.reasons.end(), [](const std::string& s) {
    return s.find("x its velocity limit") != std::string::npos;
  }));
}

// verify's certificate counts a converging plant over a velocity limit as a violation: with a
// limit no plant reaches it counts none, with one every plant exceeds it counts every plant
// that converges, and the divergences alike in both.
TEST_F(VelocityLimits, CertificateCountsThePlantsOverThem) {
  tune::TuneProblem p = Load();
  eval::VerifyOptions o;
  o.search_points = 8;
  o.polish_iterations = 0;
  o.epsilon = 0.1;
  o.beta = 0.01;
  o.threads = 2;
  const std::vector<eval::LabelledGains> sets{eval::problem_gains(p.sim)};
  p.eval.constraints.velocity_limit = {1e9, 1e9, 0};
  const eval::Verification loose = eval::verify(p.sim, p.eval, sets, o);
  p.eval.constraints.velocity_limit = {1e-9, 0, 0};
  const eval::Verification tight = eval::verify(p.sim, p.eval, sets, o);
  ASSERT_EQ(tight.certificate_plants, eval::certificate_size(0.1, 0.01));
  for (size_t cm = 0; cm < loose.cells[0].size(); ++cm) {
    const eval::VerifyCell &a = loose.cells[0][cm], &b = tight.cells[0][cm];
    EXPECT_EQ(a.cert_outside_limits, 0);
    EXPECT_EQ(a.cert_violations, a.cert_diverged + a.cert_over_budget);
    EXPECT_EQ(b.cert_diverged, a.cert_diverged);
    EXPECT_EQ(b.cert_outside_limits, tight.certificate_plants - b.cert_diverged);
    EXPECT_EQ(b.cert_violations, tight.certificate_plants);
  }
}

TEST_F(VelocityLimits, OnAPlantWithoutAUrdfOrWithoutAnyAreRefused) {
  std::string text = Replace(kProblem, "  model: urdf\n  file: robot.urdf\n", "  model: ppr\n");
  text = Replace(text, "{links.link1.mass: 5, links.link2.mass: 10, links.link3.mass: 15}",
                 "{m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}\n  nominal: {m1: 4, m2: 8, m3: 12, J3: "
                 "1.7, l: 0.8}");
  text = Replace(text, "    links.link1.mass: {relative: 0.2}\n    links.link2.mass:",
                 "    m1: {relative: 0.2}\n    m2:");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_tune_problem_text(text, "bad.yaml"); }, "bad.yaml",
                                  PositionOf(text, "velocity_limits: true", 17),
                                  {"velocity_limits: true needs a plant read from a URDF"}));
  std::string none = urdf_;  // urdfdom requires the attribute: 0 is none
  for (size_t at; (at = none.find(R"(velocity="10")")) != std::string::npos;)
    none.replace(at, std::string(R"(velocity="10")").size(), R"(velocity="0")");
  Write("robot.urdf", none);
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { Load(); }, (dir_ / "speeds.yaml").string(),
                                  PositionOf(kProblem, "velocity_limits: true", 17),
                                  {"has <limit velocity>", "velocity_limits: true"}));
}

}  // namespace
}  // namespace sltune::test

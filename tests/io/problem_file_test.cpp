#include "sltune/io/problem_file.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/model/ppr_robot.hpp"
#include "sltune/model/two_link_arm.hpp"

namespace sltune::test {
namespace {

// A valid PPR problem with two cases; every test below changes one thing in it.
constexpr const char* kBase = R"(name: base
description: two cases of the PPR robot
plant:
  model: ppr
  true:    {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}
  nominal: {m1: 4, m2: 8, m3: 12, J3: 1.7, l: 0.8}
simulation:
  step: 0.05
  horizon: 70
  mode: continuous
  settling_time: 20
  divergence_bound: 1000
disturbance:
  constant: {x: 0.5, y: 0.25, theta: 0.125}
initial:
  q: {x: 0.1, y: -0.2, theta: 0}
cases:
  - name: wave
    reference:
      x: {cos: {amplitude: 1, omega: 1}}
      y: {sin: {amplitude: 1, omega: 0.25}}
      theta: {unit: deg, cos: {amplitude: 45, omega: 0.5}}
    gains: {k1d: 1, k2d: 2, alpha1: 10.5, alpha2: 0.2, alpha_d: 10.5, k1_0: 1, k2_0: 1}
  - name: hold
    reference:
      x: {constant: 1}
      y: {constant: 2}
      theta: {unit: deg, constant: 90}
    disturbance:
      constant: {x: 0.5}
      pulses:
        - {coord: x, magnitude: 2, from: 30, to: 31}
    gains:
      k1d: 1
      k2d: 1.2
      alpha1: 1.5
      alpha2: 0.2
      alpha_d: 1.5
      k1_0: 1
      k2_0: 1
)";

// A valid two-link-arm problem (its inertia matrix is positive definite for every q).
constexpr const char* kArm = R"(name: arm
plant:
  model: arm2
  true:    {m1: 1, m2: 1, l1: 1, l2: 1, lc1: 0.5, lc2: 0.5, I1: 0.1, I2: 0.1, g: 9.81}
  nominal: {m1: 1.2, m2: 0.9, l1: 1, l2: 1, lc1: 0.5, lc2: 0.4, I1: 0.1, I2: 0.08, g: 9.81}
simulation: {step: 0.01, horizon: 5}
cases:
  - name: hold
    reference:
      q1: {unit: deg, constant: 30}
      q2: {unit: rad, sin: {amplitude: 0.1, omega: 2}}
    gains: {k1d: 1, k2d: 2, alpha1: 1, alpha2: 0.5, alpha_d: 1, k1_0: 1, k2_0: 1}
)";

// Loading `text` throws ConfigError "bad.yaml:LINE:COL: ..." at `where`, naming every phrase.
::testing::AssertionResult FailsAt(const std::string& text, Pos where,
                                   const std::vector<std::string>& phrases) {
  return ThrowsConfigErrorAt([&] { sltune::io::load_problem_text(text, "bad.yaml"); }, "bad.yaml",
                             where, phrases);
}

void ExpectReference(const sltune::sim::CoordReference& ref, double t, double r, double rd,
                     double rdd) {
  double got_r = 0, got_rd = 0, got_rdd = 0;
  ref.eval(t, got_r, got_rd, got_rdd);
  EXPECT_NEAR(got_r, r, 1e-12) << "t = " << t;
  EXPECT_NEAR(got_rd, rd, 1e-12) << "t = " << t;
  EXPECT_NEAR(got_rdd, rdd, 1e-12) << "t = " << t;
}

// ---------------------------------------------------------------------------------------------
// Valid files.

TEST(ProblemFile, BaseLoads) {
  const sltune::sim::Problem p = sltune::io::load_problem_text(kBase, "base.yaml");
  EXPECT_EQ(p.name, "base");
  EXPECT_EQ(p.source, "base.yaml");
  ASSERT_TRUE(std::holds_alternative<sltune::model::PprRobot>(p.truth));
  ASSERT_TRUE(std::holds_alternative<sltune::model::PprRobot>(p.nominal));
  const std::array<double, 5> truth{5, 10, 15, 1.5, 0.5};
  const std::array<double, 5> nominal{4, 8, 12, 1.7, 0.8};
  EXPECT_EQ(std::get<sltune::model::PprRobot>(p.truth).p, truth);
  EXPECT_EQ(std::get<sltune::model::PprRobot>(p.nominal).p, nominal);
  EXPECT_EQ(p.settings.step, 0.05);
  EXPECT_EQ(p.settings.steps, 1400);
  EXPECT_EQ(p.settings.mode, sltune::sim::Mode::kContinuous);
  EXPECT_EQ(p.settings.settling_time, 20.0);
  EXPECT_EQ(p.settings.max_abs_state, 1000.0);

  ASSERT_EQ(p.cases.size(), 2u);
  const sltune::sim::Scenario& wave = p.cases[0];
  const sltune::sim::Scenario& hold = p.cases[1];
  EXPECT_EQ(wave.name, "wave");
  EXPECT_EQ(hold.name, "hold");
  EXPECT_EQ(p.find_case("hold"), 1);
  EXPECT_EQ(p.find_case("nope"), -1);

  // The shared disturbance and initial state apply where a case gives none of its own; a
  // case's own disturbance replaces the shared one (coordinates it does not name get 0).
  EXPECT_EQ(wave.disturbance.constant, (std::vector<double>{0.5, 0.25, 0.125}));
  EXPECT_TRUE(wave.disturbance.pulses.empty());
  EXPECT_EQ(hold.disturbance.constant, (std::vector<double>{0.5, 0, 0}));
  ASSERT_EQ(hold.disturbance.pulses.size(), 1u);
  EXPECT_EQ(hold.disturbance.pulses[0].coord, 0);
  EXPECT_EQ(hold.disturbance.pulses[0].magnitude, 2.0);
  EXPECT_EQ(hold.disturbance.pulses[0].t0, 30.0);
  EXPECT_EQ(hold.disturbance.pulses[0].t1, 31.0);
  for (const auto* s : {&wave, &hold}) {
    EXPECT_EQ(s->q0, (std::vector<double>{0.1, -0.2, 0}));
    EXPECT_EQ(s->qd0, (std::vector<double>{0, 0, 0}));
    EXPECT_EQ(s->dhat0, (std::vector<double>{0, 0, 0}));
    EXPECT_EQ(s->reference.size(), 3u);
  }

  const auto& d = hold.design;
  EXPECT_EQ(d.k1d, 1.0);
  EXPECT_EQ(d.k2d, 1.2);
  EXPECT_EQ(d.alpha1, 1.5);
  EXPECT_EQ(d.alpha2, 0.2);
  EXPECT_EQ(d.alpha_d, 1.5);
  EXPECT_EQ(d.k1_0, 1.0);
  EXPECT_EQ(d.k2_0, 1.0);
  EXPECT_EQ(wave.design.k2d, 2.0);
  EXPECT_EQ(wave.design.alpha1, 10.5);
}

TEST(ProblemFile, ArmLoads) {
  const sltune::sim::Problem p = sltune::io::load_problem_text(kArm, "arm.yaml");
  ASSERT_TRUE(std::holds_alternative<sltune::model::TwoLinkArm>(p.truth));
  ASSERT_TRUE(std::holds_alternative<sltune::model::TwoLinkArm>(p.nominal));
  const std::array<double, 9> nominal{1.2, 0.9, 1, 1, 0.5, 0.4, 0.1, 0.08, 9.81};
  EXPECT_EQ(std::get<sltune::model::TwoLinkArm>(p.nominal).p, nominal);
  EXPECT_EQ(p.coordinates(), (std::vector<std::string>{"q1", "q2"}));
  EXPECT_EQ(p.settings.steps, 500);
  ASSERT_EQ(p.cases.size(), 1u);
  ExpectReference(p.cases[0].reference[0], 1.0, M_PI / 6, 0, 0);
  ExpectReference(p.cases[0].reference[1], 0.3, 0.1 * std::sin(0.6), 0.2 * std::cos(0.6),
                  -0.4 * std::sin(0.6));
}

TEST(ProblemFile, ShippedPaperProblemMatchesThePaper) {
  const sltune::sim::Problem p =
      sltune::io::load_problem(SLTUNE_SOURCE_DIR "/problems/ppr_paper.yaml");
  // Tables 1 and 2: m1 m2 m3 J3 l of the plant and of the controller's model.
  ASSERT_TRUE(std::holds_alternative<sltune::model::PprRobot>(p.truth));
  const std::array<double, 5> truth{5, 10, 15, 1.5, 0.5};
  const std::array<double, 5> nominal{4, 8, 12, 1.7, 0.8};
  EXPECT_EQ(std::get<sltune::model::PprRobot>(p.truth).p, truth);
  EXPECT_EQ(std::get<sltune::model::PprRobot>(p.nominal).p, nominal);
  // Section 4.1: 70 s sampled every 0.05 s.
  EXPECT_EQ(p.settings.step, 0.05);
  EXPECT_EQ(p.settings.steps, 1400);
  EXPECT_NEAR(p.settings.horizon(), 70.0, 1e-12);

  ASSERT_EQ(p.cases.size(), 3u);
  EXPECT_EQ(p.cases[0].name, "case_I");
  EXPECT_EQ(p.cases[1].name, "case_II");
  EXPECT_EQ(p.cases[2].name, "case_III");
  for (const auto& c : p.cases) {
    EXPECT_EQ(c.q0, (std::vector<double>{0, 0, 0}));
    EXPECT_EQ(c.qd0, (std::vector<double>{0, 0, 0}));
    EXPECT_EQ(c.dhat0, (std::vector<double>{0, 0, 0}));
    EXPECT_EQ(c.disturbance.constant, (std::vector<double>{0.5, 0.5, 0.5}));
    EXPECT_EQ(c.design.k1d, 1.0);
    EXPECT_EQ(c.design.k1_0, 1.0);
    EXPECT_EQ(c.design.k2_0, 1.0);
    EXPECT_EQ(c.design.alpha2, 0.2);
  }

  // Case I: x = cos t, y = sin(t/4), theta = 45 cos(t/2) deg; k2d = 2, alpha1 = alpha_d = 10.5.
  const auto& one = p.cases[0];
  EXPECT_EQ(one.design.k2d, 2.0);
  EXPECT_EQ(one.design.alpha1, 10.5);
  EXPECT_EQ(one.design.alpha_d, 10.5);
  for (double t : {0.0, 1.0, 17.3, 70.0}) {
    ExpectReference(one.reference[0], t, std::cos(t), -std::sin(t), -std::cos(t));
    ExpectReference(one.reference[1], t, std::sin(t / 4), std::cos(t / 4) / 4,
                    -std::sin(t / 4) / 16);
    ExpectReference(one.reference[2], t, M_PI / 4 * std::cos(t / 2), -M_PI / 8 * std::sin(t / 2),
                    -M_PI / 16 * std::cos(t / 2));
  }

  // Cases II and III: x = 1 m, y = 2 m, theta = 90 deg = pi/2 rad; k2d = 1.2, alphas 1.5.
  for (int i : {1, 2}) {
    const auto& c = p.cases[i];
    EXPECT_EQ(c.design.k2d, 1.2);
    EXPECT_EQ(c.design.alpha1, 1.5);
    EXPECT_EQ(c.design.alpha_d, 1.5);
    for (double t : {0.0, 12.5, 70.0}) {
      ExpectReference(c.reference[0], t, 1, 0, 0);
      ExpectReference(c.reference[1], t, 2, 0, 0);
      ExpectReference(c.reference[2], t, M_PI / 2, 0, 0);
    }
  }
  EXPECT_TRUE(p.cases[1].disturbance.pulses.empty());

  // Case III: an extra 2 m/s^2 on x during [30, 31) s.
  const auto& three = p.cases[2].disturbance;
  EXPECT_EQ(three.at<3>(29.95)(0), 0.5);
  EXPECT_EQ(three.at<3>(30.5)(0), 2.5);
  EXPECT_EQ(three.at<3>(30.5)(1), 0.5);
  EXPECT_EQ(three.at<3>(30.5)(2), 0.5);
  EXPECT_EQ(three.at<3>(31.0)(0), 0.5);
}

TEST(ProblemFile, DegreesAreConvertedToRadians) {
  const sltune::sim::Problem p = sltune::io::load_problem_text(kBase, "base.yaml");
  // hold: theta {unit: deg, constant: 90}
  double r = 0, rd = 1, rdd = 1;
  p.cases[1].reference[2].eval(3.0, r, rd, rdd);
  EXPECT_DOUBLE_EQ(r, M_PI / 2);
  EXPECT_EQ(rd, 0.0);
  EXPECT_EQ(rdd, 0.0);
  // A coordinate without a unit is in SI units as written.
  const std::string rad =
      Replace(kBase, "theta: {unit: deg, constant: 90}", "theta: {constant: 2}");
  double r2 = 0, rd2 = 0, rdd2 = 0;
  sltune::io::load_problem_text(rad, "rad.yaml").cases[1].reference[2].eval(3.0, r2, rd2, rdd2);
  EXPECT_EQ(r2, 2.0);
}

TEST(ProblemFile, CosineTermsEvaluateAsCosines) {
  const sltune::sim::Problem p = sltune::io::load_problem_text(kBase, "base.yaml");
  const auto& wave = p.cases[0];
  // r(0) = amplitude for a cosine, 0 for a sine.
  ExpectReference(wave.reference[0], 0.0, 1.0, 0.0, -1.0);
  ExpectReference(wave.reference[1], 0.0, 0.0, 0.25, 0.0);
  ExpectReference(wave.reference[2], 0.0, M_PI / 4, 0.0, -M_PI / 16);
  // Half a period later a cosine is at -amplitude.
  ExpectReference(wave.reference[0], M_PI, -1.0, 0.0, 1.0);
  ExpectReference(wave.reference[2], 2 * M_PI, -M_PI / 4, 0.0, M_PI / 16);
}

TEST(ProblemFile, ReferenceSumsConstantAndListOfSinusoids) {
  const std::string text =
      Replace(kBase, "x: {constant: 1}",
              "x: {constant: 0.5, sin: [{amplitude: 1, omega: 1}, "
              "{amplitude: 2, omega: 3, phase: 0.5}], cos: {amplitude: 0.25, omega: 2}}");
  const sltune::sim::Problem p = sltune::io::load_problem_text(text, "sum.yaml");
  for (double t : {0.0, 0.7, 4.2}) {
    const double r = 0.5 + std::sin(t) + 2 * std::sin(3 * t + 0.5) + 0.25 * std::cos(2 * t);
    const double rd = std::cos(t) + 6 * std::cos(3 * t + 0.5) - 0.5 * std::sin(2 * t);
    const double rdd = -std::sin(t) - 18 * std::sin(3 * t + 0.5) - std::cos(2 * t);
    ExpectReference(p.cases[1].reference[0], t, r, rd, rdd);
  }
}

// ---------------------------------------------------------------------------------------------
// Bad files: one mistake each, reported at its line and column.

TEST(ProblemFileError, MissingStep) {
  const std::string text = Replace(kBase, "  step: 0.05\n", "");
  // A missing key is reported at the mapping that lacks it (its first key).
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "horizon: 70"), {"missing key 'step'"}));
}

TEST(ProblemFileError, MissingGainInCase) {
  const std::string text = Replace(kBase, "      k2_0: 1\n", "");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k1d: 1\n"), {"missing key 'k2_0'"}));
}

TEST(ProblemFileError, MissingCases) {
  const std::string base = kBase;
  const std::string text = base.substr(0, base.find("cases:"));
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "name: base"), {"missing key 'cases'"}));
}

TEST(ProblemFileError, EmptyCaseList) {
  const std::string base = kBase;
  const std::string text = base.substr(0, base.find("cases:")) + "cases: []\n";
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "[]"), {"expected at least one case"}));
}

TEST(ProblemFileError, MisspelledKey) {
  const std::string text = Replace(kBase, "  step: 0.05", "  stpe: 0.05");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "stpe"),
                      {"unknown key 'stpe'", "did you mean 'step'", "expected one of step"}));
}

TEST(ProblemFileError, MisspelledGainName) {
  const std::string text = Replace(kBase, "      alpha_d: 1.5", "      alpha_D: 1.5");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "alpha_D"),
                      {"unknown key 'alpha_D'", "did you mean 'alpha_d'"}));
}

TEST(ProblemFileError, StringWhereNumberExpected) {
  const std::string text = Replace(kBase, "horizon: 70", "horizon: seventy");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "seventy"), {"expected a number", "'seventy'"}));
}

TEST(ProblemFileError, QuotedNumberIsAString) {
  const std::string text = Replace(kBase, "step: 0.05", "step: \"0.05\"");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "\"0.05\""), {"expected a number"}));
}

TEST(ProblemFileError, ListWhereMappingExpected) {
  const std::string text =
      Replace(kBase, "{m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}", "[5, 10, 15, 1.5, 0.5]");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "[5, 10"), {"expected a mapping", "got a list"}));
}

TEST(ProblemFileError, MappingWhereListExpected) {
  const std::string base = kBase;
  const std::string text = base.substr(0, base.find("cases:")) + "cases: {name: wave}\n";
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "{name: wave}"), {"expected a list"}));
}

TEST(ProblemFileError, ZeroMass) {
  const std::string text = Replace(kBase, "m2: 10,", "m2: 0,");
  EXPECT_TRUE(
      FailsAt(text, PositionOf(text, "m2: 0,", 4), {"expected a positive value", "m2 [kg]"}));
}

TEST(ProblemFileError, NegativeMass) {
  const std::string text = Replace(kBase, "m3: 12,", "m3: -12,");
  EXPECT_TRUE(
      FailsAt(text, PositionOf(text, "-12"), {"expected a positive value", "m3 [kg]", "-12"}));
}

TEST(ProblemFileError, NegativeInertia) {
  const std::string text = Replace(kBase, "J3: 1.7,", "J3: -1.7,");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "-1.7"), {"expected a value >= 0", "J3"}));
}

TEST(ProblemFileError, ZeroStep) {
  const std::string text = Replace(kBase, "step: 0.05", "step: 0");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "step: 0", 6), {"expected a positive number"}));
}

TEST(ProblemFileError, NegativeStep) {
  const std::string text = Replace(kBase, "step: 0.05", "step: -0.05");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "-0.05"), {"expected a positive number"}));
}

TEST(ProblemFileError, HorizonNotWholeNumberOfSteps) {
  const std::string text = Replace(kBase, "horizon: 70", "horizon: 70.01");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "70.01"), {"whole number of steps"}));
}

TEST(ProblemFileError, HorizonWithTooManySteps) {
  // 3e9 s / 0.05 s = 6e10 steps: more than the step counter (an int) can hold.
  const std::string text = Replace(kBase, "horizon: 70", "horizon: 3e9");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "3e9"), {"expected"}));
}

TEST(ProblemFileError, SettlingTimeAfterHorizon) {
  const std::string text = Replace(kBase, "settling_time: 20", "settling_time: 80");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "settling_time: 80", 15),
                      {"expected a time in [0, horizon]"}));
}

TEST(ProblemFileError, UnknownPlantModel) {
  const std::string text = Replace(kBase, "model: ppr", "model: scara");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "scara"),
                      {"unknown value 'scara'", "expected one of ppr, arm2"}));
}

TEST(ProblemFileError, UnknownPlantParameter) {
  const std::string text = Replace(kBase, "l: 0.8}", "L: 0.8}");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "L: 0.8"), {"unknown key 'L'"}));
}

TEST(ProblemFileError, UnknownReferenceCoordinate) {
  const std::string text = Replace(kBase, "      y: {sin", "      z: {sin");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "z: {sin"),
                      {"unknown key 'z'", "expected one of x, y, theta"}));
}

TEST(ProblemFileError, MissingReferenceCoordinate) {
  const std::string text = Replace(kBase, "      y: {constant: 2}\n", "");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "x: {constant: 1}"), {"missing key 'y'"}));
}

TEST(ProblemFileError, UnknownDisturbanceCoordinate) {
  const std::string text = Replace(kBase, "theta: 0.125}", "phi: 0.125}");
  EXPECT_TRUE(
      FailsAt(text, PositionOf(text, "phi"), {"unknown key 'phi'", "expected one of x, y, theta"}));
}

TEST(ProblemFileError, UnknownInitialCoordinate) {
  const std::string text =
      Replace(kBase, "q: {x: 0.1, y: -0.2, theta: 0}", "q: {x: 0.1, yy: -0.2, theta: 0}");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "yy"), {"unknown key 'yy'", "did you mean 'y'"}));
}

TEST(ProblemFileError, UnknownPulseCoordinate) {
  const std::string text = Replace(kBase, "coord: x", "coord: z");
  EXPECT_TRUE(
      FailsAt(text, PositionOf(text, "coord: z", 7), {"unknown coordinate 'z'", "x, y, theta"}));
}

TEST(ProblemFileError, UnknownMode) {
  const std::string text = Replace(kBase, "mode: continuous", "mode: discrete");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "discrete"),
                      {"unknown value 'discrete'", "expected one of continuous, sampled"}));
}

TEST(ProblemFileError, DegreesOnALinearCoordinate) {
  const std::string text = Replace(kBase, "x: {constant: 1}", "x: {unit: deg, constant: 1}");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "deg, constant: 1}"),
                      {"unknown value 'deg'", "expected one of m"}));
}

TEST(ProblemFileError, NegativeFrequency) {
  const std::string text = Replace(kBase, "omega: 0.25", "omega: -0.25");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "-0.25"), {"expected a number >= 0"}));
}

TEST(ProblemFileError, SingularPprInertia) {
  // J3 = 0 and l = 0 leave the theta row of M(q) zero.
  const std::string text = Replace(kBase, "J3: 1.5, l: 0.5}", "J3: 0, l: 0}");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "{m1: 5"), {"not positive definite"}));
}

TEST(ProblemFileError, SingularArmInertia) {
  // lc2 = 0 and I2 = 0 leave the q2 row of M(q) zero.
  const std::string text = Replace(kArm, "lc2: 0.4, I1: 0.1, I2: 0.08", "lc2: 0, I1: 0.1, I2: 0");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "{m1: 1.2"), {"not positive definite"}));
}

TEST(ProblemFileError, DuplicateKey) {
  const std::string text = Replace(kBase, "  horizon: 70\n", "  horizon: 70\n  horizon: 80\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "horizon: 80"), {"duplicate key 'horizon'"}));
}

TEST(ProblemFileError, DuplicateKeyInFlowMapping) {
  const std::string text = Replace(kBase, "k1_0: 1, k2_0: 1}", "k1_0: 1, k2_0: 1, k1d: 3}");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k1d: 3"), {"duplicate key 'k1d'"}));
}

TEST(ProblemFileError, DuplicateTopLevelKey) {
  const std::string text = std::string(kBase) + "name: again\n";
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "name: again"), {"duplicate key 'name'"}));
}

TEST(ProblemFileError, NanValue) {
  const std::string text = Replace(kBase, "step: 0.05", "step: .nan");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, ".nan"), {"expected a finite number", ".nan"}));
}

TEST(ProblemFileError, InfValue) {
  const std::string text = Replace(kBase, "horizon: 70", "horizon: .inf");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, ".inf"), {"expected a finite number", ".inf"}));
}

TEST(ProblemFileError, NegativeInfDisturbance) {
  const std::string text = Replace(kBase, "{x: 0.5, y: 0.25", "{x: -.inf, y: 0.25");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "-.inf"), {"expected a finite number"}));
}

TEST(ProblemFileError, NegativeLearningRate) {
  const std::string text = Replace(kBase, "      alpha2: 0.2", "      alpha2: -0.2");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "alpha2: -0.2", 8), {"expected a number >= 0"}));
}

TEST(ProblemFileError, ZeroGain) {
  const std::string text = Replace(kBase, "      k2d: 1.2", "      k2d: 0");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k2d: 0", 5), {"expected a positive number"}));
}

TEST(ProblemFileError, PulseEndsBeforeItStarts) {
  const std::string text = Replace(kBase, "to: 31", "to: 29");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "29"), {"expected an end time after 'from'"}));
}

TEST(ProblemFileError, PulseEndsWhenItStarts) {
  const std::string text = Replace(kBase, "to: 31", "to: 30");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "to: 30", 4), {"expected an end time after 'from'"}));
}

TEST(ProblemFileError, DuplicateCaseName) {
  const std::string text = Replace(kBase, "name: hold", "name: wave");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "name: wave", 6, 2), {"duplicate case name 'wave'"}));
}

TEST(ProblemFileError, CaseNameWithSpace) {
  const std::string text = Replace(kBase, "name: hold", "name: on hold");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "on hold"), {"without spaces or slashes"}));
}

TEST(ProblemFileError, YamlSyntaxError) {
  const std::string text = Replace(kBase, "  horizon: 70\n", "  horizon: 70: 71\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, ": 71"), {"YAML syntax error"}));
}

TEST(ProblemFileError, EmptyValueIsReportedAtItsKey) {
  // `step:` with nothing after it: the offending line is the one holding `step:`.
  const std::string text = Replace(kBase, "  step: 0.05\n", "  step:\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "step:"), {"expected a number", "got nothing"}));
}

TEST(ProblemFileError, SelectUnknownCase) {
  const sltune::sim::Problem p = sltune::io::load_problem_text(kBase, "base.yaml");
  EXPECT_EQ(sltune::io::select_cases(p, {}).size(), 2u);
  const auto one = sltune::io::select_cases(p, {"hold"});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], &p.cases[1]);
  try {
    sltune::io::select_cases(p, {"hodl"});
    ADD_FAILURE() << "an unknown case was selected";
  } catch (const sltune::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("base.yaml: ", 0), 0u) << what;
    EXPECT_NE(what.find("no case 'hodl'"), std::string::npos) << what;
    EXPECT_NE(what.find("did you mean 'hold'"), std::string::npos) << what;
    EXPECT_NE(what.find("expected one of wave, hold"), std::string::npos) << what;
  }
}

TEST(ProblemFileError, SelectedCaseErrorsBlameWhereTheNamesCameFrom) {
  const sltune::sim::Problem p = sltune::io::load_problem_text(kBase, "base.yaml");
  auto message = [&](const std::vector<std::string>& names, const std::string& where) {
    try {
      sltune::io::select_cases(p, names, where);
    } catch (const sltune::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message({"hodl"}, "--case"),
            "--case: no case 'hodl' (did you mean 'hold'?); expected one of wave, hold");
  EXPECT_EQ(message({"hold", "wave", "hold"}, "--case"),
            "--case: case 'hold' is named twice; name each case once");
  EXPECT_EQ(message({"hold", "hold"}, ""),
            "base.yaml: case 'hold' is named twice; name each case once");
}

// ---------------------------------------------------------------------------------------------
// The real arm's loop: timing, sensing, drive (docs/real-arm.md).

TEST(ProblemFile, RealLoopSectionsLoad) {
  const std::string text = std::string(kBase) +
                           "timing: {delay: 2}\n"
                           "sensing:\n"
                           "  position: {resolution: 1e-5, noise: {y: 1e-4}}\n"
                           "  velocity: {from: difference, cutoff: 100}\n"
                           "  seed: 7\n"
                           "drive: {lag: 0.002, rate_limit: 1000, saturation: {x: 50, theta: 5}}\n";
  const sltune::sim::RealLoop loop = sltune::io::load_problem_text(text, "loop.yaml").settings.loop;
  EXPECT_EQ(loop.delay, 2);
  EXPECT_EQ(loop.position_resolution, (std::vector<double>{1e-5, 1e-5, 1e-5}));
  EXPECT_EQ(loop.position_noise, (std::vector<double>{0, 1e-4, 0}));
  EXPECT_TRUE(loop.differenced);
  EXPECT_EQ(loop.velocity_cutoff, 100.0);
  EXPECT_EQ(loop.seed, 7u);
  EXPECT_EQ(loop.lag, 0.002);
  EXPECT_EQ(loop.rate_limit, (std::vector<double>{1000, 1000, 1000}));
  EXPECT_EQ(loop.saturation, (std::vector<double>{50, 0, 5}));
  EXPECT_FALSE(loop.elastic);
  EXPECT_TRUE(loop.active());
  EXPECT_FALSE(sltune::io::load_problem_text(kBase, "base.yaml").settings.loop.active());
}

// A URDF plant's refusals say where in the problem file and what is there instead: the
// payload's link (the URDF's links, the nearest name), a missing URDF (resolved how).
TEST(ProblemFile, UrdfPlantRefusalsNameTheKeyAndWhatIsThere) {
  const std::string urdf = source_path("robots/ur5e.urdf");
  auto problem = [&](const std::string& file, const std::string& link) {
    return "name: t\nplant:\n  model: urdf\n  file: " + file + "\n  payload: {link: " + link +
           ", mass: 1}\nsimulation: {step: 0.01, horizon: 1}\ncases:\n  - name: c\n"
           "    reference: {shoulder_pan_joint: {constant: 0}}\n"
           "    gains: {k1d: 1, k2d: 2, alpha1: 1, alpha2: 0.5, alpha_d: 1, k1_0: 1, k2_0: 1}\n";
  };
  const std::string typo = problem(urdf, "tool_0");
  EXPECT_TRUE(FailsAt(typo, PositionOf(typo, "tool_0"),
                      {"no link 'tool_0' in ur5e.urdf", "its links: ", "base_link", "wrist_3_link",
                       "(did you mean 'tool0'?)"}));
  const std::string missing = problem("robots/none.urdf", "tool0");
  EXPECT_TRUE(FailsAt(missing, PositionOf(missing, "robots/none.urdf"),
                      {"no URDF file robots/none.urdf",
                       "a relative path is taken from the problem file's folder"}));
}

TEST(ProblemFile, RealLoopRefusals) {
  const std::string base(kBase);
  struct Bad {
    std::string add, marker;
    std::vector<std::string> phrases;
  };
  const std::vector<Bad> cases{
      {"timing: {delay: 11}\n", "11", {"expected a delay of 0 to 10 whole samples"}},
      {"timing: {delay: -1}\n", "-1", {"expected a delay of 0 to 10"}},
      {"timing: {delay: 1.5}\n", "1.5", {"expected"}},
      {"timing: {lag: 1}\n", "lag", {"unknown key 'lag'", "delay"}},
      {"sensing: {position: {resolution: -1}}\n", "-1", {"expected a number >= 0"}},
      {"sensing: {position: {noise: {z: 1}}}\n", "z: 1", {"unknown", "'z'"}},
      {"sensing: {velocity: {from: difference, noise: 0.1}}\n",
       "0.1",
       {"noise is for from: measured"}},
      {"sensing: {velocity: {from: measured, cutoff: 100}}\n",
       "100",
       {"cutoff filters a differenced velocity"}},
      {"sensing: {velocity: {from: encoder}}\n", "encoder", {"measured", "difference"}},
      {"sensing: {velocity: {noise: 0.1}}\n", "{noise", {"missing key 'from'"}},
      {"drive: {lag: 0}\n", "0}", {"expected a positive number"}},
      {"drive: {rate_limit: {x: -5}}\n", "-5", {"expected a rate limit in N m/s >= 0"}},
      {"drive: {saturation: urdf}\n", "urdf", {"saturation: urdf needs a plant read from a URDF or MJCF"}},
  };
  for (const Bad& b : cases) {
    SCOPED_TRACE(b.add);
    const std::string text = base + b.add;
    EXPECT_TRUE(FailsAt(text,
                        PositionOf(
                            text, b.marker, 0,
                            1 +
                                [&] {
                                  int n = 0;  // the marker's occurrences in the base text
                                  for (size_t at = base.find(b.marker); at != std::string::npos;
                                       at = base.find(b.marker, at + 1))
                                    ++n;
                                  return n;
                                }()),
                        b.phrases));
  }
}

}  // namespace
}  // namespace sltune::test

// Task references: quintic (minimum-jerk) segments through waypoints and samples, the
// not-a-knot spline through positions, and the problem file's `reference: {waypoints: ...}` and
// `reference: {file: PATH}` - against facts that hold whatever the implementation: the
// boundary conditions, the minimum-jerk profile, a spline reproducing any cubic, and a CSV
// sampled from the paper's Case I reproducing Case I. Bad files are refused at line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/scenario.hpp"

namespace {

using namespace sltune;

struct Rdd {
  double r, rd, rdd;
};
Rdd At(const sim::Path& p, double t) {
  Rdd x;
  p.eval(t, x.r, x.rd, x.rdd);
  return x;
}

TEST(Path, QuinticSegmentsTakeTheGivenValuesAtEveryWaypoint) {
  const std::vector<double> t{0, 0.7, 2.0, 2.5}, y{0.3, -1.2, 0.4, 2.0}, v{0, 1.5, -0.5, 0},
      a{0, -3.0, 2.0, 0};
  const sim::Path p = sim::quintic_path(t, y, v, a);
  for (size_t i = 0; i < t.size(); ++i) {
    const Rdd x = At(p, t[i]);  // exactly: the segment starting there, or the end
    EXPECT_EQ(x.r, y[i]);
    EXPECT_EQ(x.rd, v[i]);
    EXPECT_EQ(x.rdd, a[i]);
    if (i == 0) continue;
    // ...and the segment before ends on them (continuity), to rounding.
    const std::array<double, 6>& c = p.c[i - 1];
    const double T = t[i] - t[i - 1];
    EXPECT_NEAR(c[0] + T * (c[1] + T * (c[2] + T * (c[3] + T * (c[4] + T * c[5])))), y[i], 1e-13);
    EXPECT_NEAR(c[1] + T * (2 * c[2] + T * (3 * c[3] + T * (4 * c[4] + T * 5 * c[5]))), v[i],
                1e-12);
    EXPECT_NEAR(2 * c[2] + T * (6 * c[3] + T * (12 * c[4] + T * 20 * c[5])), a[i], 1e-11);
  }
  const Rdd held = At(p, 9.0);  // the last waypoint held
  EXPECT_EQ(held.r, 2.0);
  EXPECT_EQ(held.rd, 0.0);
  EXPECT_EQ(held.rdd, 0.0);
}

// Rest to rest from 0 to 1 in T: the minimum-jerk profile 10 s^3 - 15 s^4 + 6 s^5, s = t / T
// (Flash and Hogan 1985): half way at T/2 with the peak speed 15 / (8 T).
TEST(Path, RestToRestIsTheMinimumJerkProfile) {
  const double T = 2.5;
  const sim::Path p = sim::quintic_path({0, T}, {0, 1}, {0, 0}, {0, 0});
  for (double s : {0.1, 0.25, 0.5, 0.8}) {
    const Rdd x = At(p, s * T);
    EXPECT_NEAR(x.r, 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5), 1e-14);
    EXPECT_NEAR(x.rd, (30 * s * s - 60 * s * s * s + 30 * std::pow(s, 4)) / T, 1e-14);
  }
  EXPECT_NEAR(At(p, T / 2).rd, 15 / (8 * T), 1e-14);
  EXPECT_NEAR(At(p, T / 2).rdd, 0, 1e-14);
}

// The not-a-knot spline reproduces every cubic (its error term has the fourth derivative), on
// uneven knots, with its derivatives; a parabola through three points; a line through two.
TEST(Path, SplineReproducesCubics) {
  auto cubic = [](double t) { return 0.5 - 1.2 * t + 0.7 * t * t - 0.15 * t * t * t; };
  auto d1 = [](double t) { return -1.2 + 1.4 * t - 0.45 * t * t; };
  auto d2 = [](double t) { return 1.4 - 0.9 * t; };
  const std::vector<double> t{0, 0.3, 1.1, 1.5, 2.6, 3.0, 4.2};
  std::vector<double> y;
  for (double x : t) y.push_back(cubic(x));
  const sim::Path p = sim::spline_path(t, y);
  for (double x = 0; x <= 4.2; x += 0.05) {
    const Rdd s = At(p, x);
    EXPECT_NEAR(s.r, cubic(x), 1e-12) << x;
    EXPECT_NEAR(s.rd, d1(x), 1e-11) << x;
    EXPECT_NEAR(s.rdd, d2(x), 1e-10) << x;
  }
  const Rdd end = At(p, 4.2);
  EXPECT_NEAR(end.rd, d1(4.2), 1e-11);
  EXPECT_NEAR(end.rdd, d2(4.2), 1e-10);
  auto parabola = [](double x) { return 2 - x + 3 * x * x; };
  const sim::Path q = sim::spline_path({0, 0.4, 1.5}, {parabola(0), parabola(0.4), parabola(1.5)});
  EXPECT_NEAR(At(q, 1.0).r, parabola(1.0), 1e-13);
  EXPECT_NEAR(At(q, 1.0).rdd, 6, 1e-12);
  const sim::Path line = sim::spline_path({0, 2}, {1, 5});
  EXPECT_NEAR(At(line, 0.5).r, 2, 1e-15);
  EXPECT_NEAR(At(line, 0.5).rd, 2, 1e-15);
}

class TaskReference : public test::TempDirTest {
 protected:
  TaskReference() : TempDirTest("sltune_task_") {}

  /// ppr_paper.yaml on a 20 s horizon, case_I's reference replaced by `reference`.
  std::string PaperWith(const std::string& reference) const {
    std::string text = test::ReadFile(test::source_path("problems/ppr_paper.yaml"));
    text = test::Replace(text, "horizon: 70 ", "horizon: 20 ");
    if (reference.empty()) return text;
    const size_t a = text.find("    reference:\n", text.find("name: case_I"));
    const size_t b = text.find("    gains:", a);
    return text.replace(a, b - a, "    reference: " + reference + "\n");
  }

  /// Case I's references sampled every 1 ms over [0, 20] s (positions, and with
  /// `derivatives` their exact qdot and qddot).
  std::string CaseICsv(const sim::Scenario& c, bool derivatives) const {
    std::string s = "t,x,y,theta";
    if (derivatives) s += ",qdot:x,qdot:y,qdot:theta,qddot:x,qddot:y,qddot:theta";
    s += "\n";
    char buf[64];
    for (int i = 0; i <= 20000; ++i) {
      const double t = i * 1e-3;
      double r[3], rd[3], rdd[3];
      for (int k = 0; k < 3; ++k) c.reference[k].eval(t, r[k], rd[k], rdd[k]);
      std::snprintf(buf, sizeof buf, "%.17g", t);
      s += buf;
      for (int k = 0; k < (derivatives ? 9 : 3); ++k) {
        std::snprintf(buf, sizeof buf, ",%.17g", (k < 3 ? r : k < 6 ? rd : rdd)[k % 3]);
        s += buf;
      }
      s += "\n";
    }
    return s;
  }
};

void ExpectSameTracking(const sim::RolloutResult<double>& a, const sim::RolloutResult<double>& b,
                        double tol, const std::string& what) {
  ASSERT_EQ(a.diverged, b.diverged) << what;
  if (b.diverged) {  // the paper's gains diverge on Case I sampled: at the same sample
    EXPECT_EQ(a.t_fail, b.t_fail) << what;
    return;
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(a.whole.ise(i) - b.whole.ise(i)), tol * std::abs(b.whole.ise(i)))
        << what << " ise " << i;
    EXPECT_LE(std::abs(a.peak_u(i) - b.peak_u(i)), tol * std::abs(b.peak_u(i)))
        << what << " peak u " << i;
    EXPECT_LE(std::abs(a.final_error(i) - b.final_error(i)), tol * 1e-3 + tol * std::abs(b.final_error(i)))
        << what << " final error " << i;
  }
}

// Case I as a recorded trajectory: with its exact derivatives the run is Case I's to rounding;
// from the positions alone (the spline's derivatives) within 1e-5. Reference and fast paths.
TEST_F(TaskReference, ACsvSampledFromCaseIReproducesCaseI) {
  const sim::Problem paper = io::load_problem_text(PaperWith(""), (dir_ / "paper.yaml").string());
  const sim::Scenario& sinusoids = paper.cases[0];
  for (const bool derivatives : {true, false}) {
    Write("case_I.csv", CaseICsv(sinusoids, derivatives));
    const sim::Problem p = io::load_problem(Write("task.yaml", PaperWith("{file: case_I.csv}")));
    ASSERT_EQ(p.reference_files.size(), 1u);
    const double tol = derivatives ? 1e-10 : 1e-5;
    for (const sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      const std::string what =
          std::string(derivatives ? "exact derivatives, " : "positions only, ") +
          std::string(sim::to_string(mode));
      ExpectSameTracking(sim::simulate(p, p.cases[0], p.cases[0].design, mode),
                         sim::simulate(paper, sinusoids, sinusoids.design, mode), tol, what);
      sim::SimSettings set = p.settings;
      set.mode = mode;
      const auto& truth = std::get<model::PprRobot>(p.truth);
      const auto& nominal = std::get<model::PprRobot>(p.nominal);
      ExpectSameTracking(
          sim::rollout_fast(truth, nominal, p.cases[0], sim::make_grid(p.cases[0], set), set,
                            p.cases[0].design),
          sim::rollout_fast(truth, nominal, sinusoids, sim::make_grid(sinusoids, set), set,
                            sinusoids.design),
          tol, what + " (fast)");
    }
  }
}

TEST_F(TaskReference, WaypointsAreReachedAtTheirTimesAndTheLastHeld) {
  const std::string ref =
      "{waypoints: [{t: 0, q: {x: 0, y: 0, theta: 0}},"
      " {t: 4, q: {x: 1, y: 2, theta: 1.5}, qdot: {x: 0.1}},"
      " {t: 9, q: {x: -1, y: 0.5, theta: 0}}]}";
  const sim::Problem p = io::load_problem(Write("task.yaml", PaperWith(ref)));
  const double q[3][3] = {{0, 0, 0}, {1, 2, 1.5}, {-1, 0.5, 0}};
  const double times[3] = {0, 4, 9};
  for (int w = 0; w < 3; ++w)
    for (int i = 0; i < 3; ++i) {
      double r, rd, rdd;
      p.cases[0].reference[i].eval(times[w], r, rd, rdd);
      EXPECT_EQ(r, q[w][i]);
      EXPECT_EQ(rd, w == 1 && i == 0 ? 0.1 : 0.0);
      EXPECT_EQ(rdd, 0.0);
      p.cases[0].reference[i].eval(15.0, r, rd, rdd);
      EXPECT_EQ(r, q[2][i]);
    }
  EXPECT_FALSE(sim::simulate(p, p.cases[0], p.cases[0].design, sim::Mode::kContinuous).diverged);
}

// Each refusal: one line with the file, line and column.
TEST_F(TaskReference, BadTrajectoryFilesAreRefusedWithTheirPosition) {
  struct Bad {
    std::string csv;
    test::Pos at;
    std::string phrase;
  };
  const std::string ok_rows = "0,1,2,3\n10,1,2,3\n20,1,2,3\n";
  const std::vector<Bad> bad = {
      {"time,x,y,theta\n" + ok_rows, {1, 1}, "expected t"},
      {"t,x,y,tehta\n" + ok_rows, {1, 7}, "unknown column 'tehta'"},
      {"t,x,y\n0,1,2\n20,1,2\n", {1, 1}, "no column for coordinate 'theta'"},
      {"t,x,y,theta,x\n0,1,2,3,1\n20,1,2,3,1\n", {1, 13}, "appears twice"},
      {"t,x,y,theta,qdot:x\n0,1,2,3,0\n20,1,2,3,0\n", {1, 13}, "expected both"},
      {"t,x,y,theta\n0,1,2,3\n10,1,nan,3\n20,1,2,3\n", {3, 6}, "expected a finite number"},
      {"t,x,y,theta\n0,1,2,3\n10,1,2,1e999\n20,1,2,3\n", {3, 8}, "expected a finite number"},
      {"t,x,y,theta\n0,1,2,3\n10,1,2\n20,1,2,3\n", {3, 6}, "3 fields; expected 4"},
      {"t,x,y,theta\n0,1,2,3\n10,1,2,3\n10,1,2,3\n20,1,2,3\n", {4, 1}, "strictly increasing"},
      {"t,x,y,theta\n0,1,2,3\n15,1,2,3\n", {3, 1}, "up to the horizon"},
      {"t,x,y,theta\n0.5,1,2,3\n20,1,2,3\n", {2, 1}, "from t = 0"},
  };
  for (const Bad& b : bad) {
    const std::string csv = Write("path.csv", b.csv);
    const std::string yaml = Write("task.yaml", PaperWith("{file: path.csv}"));
    EXPECT_TRUE(test::ThrowsConfigErrorAt([&] { io::load_problem(yaml); }, csv, b.at, {b.phrase}))
        << b.csv;
  }
  const std::string yaml = Write("task.yaml", PaperWith("{file: missing.csv}"));
  EXPECT_TRUE(test::ThrowsConfigErrorAt([&] { io::load_problem(yaml); }, yaml,
                                        test::PositionOf(test::ReadFile(yaml), "missing.csv"),
                                        {"cannot read the trajectory file"}));
}

TEST_F(TaskReference, BadWaypointsAreRefusedWithTheirPosition) {
  struct Bad {
    std::string ref, marker, phrase;
    size_t skip = 0;
  };
  const std::vector<Bad> bad = {
      {"{waypoints: [{t: 1, q: {x: 0, y: 0, theta: 0}}]}", "t: 1", "first waypoint at t: 0", 3},
      {"{waypoints: [{t: 0, q: {x: 0, y: 0, theta: 0}}, {t: 0, q: {x: 0, y: 0, theta: 0}}]}",
       "t: 0, q: {x: 0, y: 0, theta: 0}}]", "after the previous waypoint", 3},
      {"{waypoints: [{t: 0, q: {x: 0, y: 0}}]}", "{x: 0, y: 0}", "'theta' has none"},
      {"{waypoints: [{t: 0, q: {x: 0, y: 0, theta: 0, z: 1}}]}", "z: 1", "unknown"},
      {"{waypoints: [{t: 0, q: {x: 0, y: 0, theta: 0}, qdot: {x: .inf}}]}", ".inf", "number"},
      {"{waypoints: []}", "[]", "at least one waypoint"},
  };
  for (const Bad& b : bad) {
    const std::string yaml = Write("task.yaml", PaperWith(b.ref));
    EXPECT_TRUE(test::ThrowsConfigErrorAt([&] { io::load_problem(yaml); }, yaml,
                                          test::PositionOf(test::ReadFile(yaml), b.marker, b.skip),
                                          {b.phrase}))
        << b.ref;
  }
}

// A robot whose joint is literally called `file`: a mapping under it is its own reference, a
// scalar is a trajectory file.
TEST_F(TaskReference, ACoordinateNamedFileIsNotMistaken) {
  Write("one.urdf", R"(<robot name="one"><link name="base"/>
  <joint name="file" type="continuous"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/></joint>
  <link name="arm"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
)");
  auto problem = [&](const std::string& ref) {
    return "name: one\nplant: {model: urdf, file: one.urdf}\n"
           "simulation: {step: 0.01, horizon: 1}\n"
           "cases:\n  - name: c\n    reference: " + ref + "\n"
           "    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}\n";
  };
  const sim::Problem own = io::load_problem(Write("a.yaml", problem("{file: {constant: 0.25}}")));
  EXPECT_EQ(own.cases[0].reference[0].offset, 0.25);
  EXPECT_TRUE(own.reference_files.empty());
  Write("path.csv", "t,file\n0,0.5\n1,0.5\n");
  const sim::Problem csv = io::load_problem(Write("b.yaml", problem("{file: path.csv}")));
  double r, rd, rdd;
  csv.cases[0].reference[0].eval(0.3, r, rd, rdd);
  EXPECT_EQ(r, 0.5);
  EXPECT_EQ(csv.reference_files.size(), 1u);
}

}  // namespace

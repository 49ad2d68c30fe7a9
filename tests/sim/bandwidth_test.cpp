// The learned loop's bandwidth: its poles (control::continuous_poles, sampled_poles) checked
// against the modes of the rollout itself, identified from its error trace without the
// polynomial; the disk test behind constraints.bandwidth against the roots; the constraint in an
// evaluation and in the problem file.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "../../src/sim/rollout_stats.hpp"
#include "../test_util.hpp"
#include "sltune/control/loop_poles.hpp"
#include "sltune/eval/evaluator.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/tune_report.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::test {
namespace {

using Complex = std::complex<double>;

/// The roots of a monic polynomial with coefficients c[0] ... c[n-1] of s^0 ... s^(n-1).
std::vector<Complex> Roots(const std::vector<double>& c) {
  const int n = static_cast<int>(c.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1;
  for (int i = 0; i < n; ++i) C(i, n - 1) = -c[i];
  const Eigen::VectorXcd ev = C.eigenvalues();
  return {ev.data(), ev.data() + n};
}

/// The modes of a sequence x_k that a linear loop of order n makes: the least-squares fit of
/// x_(k+n) = sum_j a_j x_(k+j) over samples [from, from + count), the roots of
/// z^n - sum_j a_j z^j, as s = ln(z) / h, slowest first.
std::vector<Complex> Modes(const std::vector<double>& x, int n, int from, int count, double h) {
  Eigen::MatrixXd A(count, n);
  Eigen::VectorXd b(count);
  for (int r = 0; r < count; ++r) {
    for (int j = 0; j < n; ++j) A(r, j) = x[from + r + j];
    b(r) = x[from + r + n];
  }
  const Eigen::VectorXd a = A.colPivHouseholderQr().solve(b);
  std::vector<double> c(n);
  for (int j = 0; j < n; ++j) c[j] = -a(j);
  std::vector<Complex> s;
  for (const Complex& z : Roots(c)) s.push_back(std::log(z) / h);
  std::sort(s.begin(), s.end(),
            [](const Complex& p, const Complex& q) { return std::abs(p) < std::abs(q); });
  return s;
}

/// The poles with each pair given once as LoopPole does (Im >= 0), slowest first.
std::vector<control::LoopPole> AsPoles(const std::vector<Complex>& s) {
  std::vector<control::LoopPole> out;
  for (const Complex& x : s)
    if (x.imag() >= -1e-9 * std::abs(x))
      out.push_back({std::abs(x) / (2 * std::numbers::pi), -x.real() / std::abs(x),
                     x.imag() > 1e-9 * std::abs(x)});
  return out;
}

void ExpectSamePoles(const std::vector<control::LoopPole>& got,
                     const std::vector<control::LoopPole>& want, size_t count, double rel) {
  ASSERT_GE(got.size(), count);
  ASSERT_GE(want.size(), count);
  for (size_t i = 0; i < count; ++i) {
    EXPECT_NEAR(got[i].hz, want[i].hz, rel * want[i].hz) << "pole " << i;
    EXPECT_NEAR(got[i].zeta, want[i].zeta, rel) << "pole " << i;
    EXPECT_EQ(got[i].pair, want[i].pair) << "pole " << i;
  }
}

/// The exactly modelled PPR robot from a small error towards a still reference, the gains held
/// (alpha1 = alpha2 = 0): the error on x is the output of the linear learned loop alone.
std::vector<double> ErrorOnX(const control::Design<double>& d, sim::SimSettings set) {
  const auto plant = ppr_table1();
  sim::Scenario sc;
  sc.name = "still";
  sc.reference.resize(3);
  sc.disturbance.constant = {0.3, 0, 0};
  sc.q0 = {1e-3, 0, 0};
  sc.qd0 = {2e-3, 0, 0};
  sc.dhat0 = {0, 0, 0};
  sim::Trace trace(3, set.steps + 1, set.loop.active());
  const auto r = sim::rollout(plant, plant, sc, set, d, &trace);
  EXPECT_FALSE(r.diverged);
  std::vector<double> e;
  for (int k = 0; k < trace.used; ++k) e.push_back(trace.rows(k, 1 + 6) - trace.rows(k, 1));
  return e;
}

control::Design<double> Held() {
  // s^3 + 10 s^2 + 70 s + 100: a pair at 1.18 Hz (zeta 0.55) and a real pole at 0.29 Hz
  return MakeDesign({25, 10, 0, 0, 4, 30, 6});
}

TEST(Bandwidth, TheContinuousPolesAreTheModesOfTheRollout) {
  sim::SimSettings set;
  set.step = 0.005;
  set.steps = 2000;
  const control::Design<double> d = Held();
  const auto modes = Modes(ErrorOnX(d, set), 3, 0, 1000, set.step);
  const auto poles = control::continuous_poles(d, d.k1_0, d.k2_0);
  ASSERT_EQ(poles.size(), 2u) << "a pair and a real pole";
  ExpectSamePoles(poles, AsPoles(modes), 2, 1e-6);
  // Without d_hat's learning the loop is that of (e, e'): s^2 + k2 s + k1.
  control::Design<double> fixed = d;
  fixed.alpha_d = 0;
  const auto two = control::continuous_poles(fixed, 30, 6);
  ASSERT_EQ(two.size(), 1u);
  EXPECT_NEAR(two[0].hz, std::sqrt(30.0) / (2 * std::numbers::pi), 1e-12);
  EXPECT_NEAR(two[0].zeta, 6 / (2 * std::sqrt(30.0)), 1e-12);
}

// At 20 ms a sample the sampled loop's own pair is 10 % faster than the continuous one, 30 %
// with a sample of delay; the rollout's modes are the sampled ones to 1e-6.
TEST(Bandwidth, TheSampledPolesAreTheModesOfTheRolloutWithItsDelay) {
  const control::Design<double> d = Held();
  for (int delay : {0, 1}) {
    SCOPED_TRACE("delay " + std::to_string(delay));
    sim::SimSettings set;
    set.step = 0.02;
    set.steps = 600;
    set.mode = sim::Mode::kSampled;
    set.loop.delay = delay;
    const auto poles = control::sampled_poles(d, d.k1_0, d.k2_0, set.step, delay);
    const auto modes = AsPoles(Modes(ErrorOnX(d, set), delay + 4, 3, 300, set.step));
    const int own = control::own_poles(poles, true);
    EXPECT_EQ(own, 2) << "the pair and the real pole";
    ExpectSamePoles(poles, modes, static_cast<size_t>(own), 1e-6);
    const auto continuous = control::continuous_poles(d, d.k1_0, d.k2_0);
    EXPECT_GT(std::abs(poles[1].hz / continuous[1].hz - 1), 1e-3) << "the test tells them apart";
    EXPECT_GT(poles[own].hz, 3 * poles[own - 1].hz) << "the hold's and the delay's: faster";
  }
}

// 20000 random loops on a log scale of every gain: the disk test's margin is positive exactly
// when every root of the loop's polynomial, found as eigenvalues, is slower than W (wherever
// the fastest is not within 1e-6 of W).
TEST(Bandwidth, TheDiskTestIsPositiveExactlyWhenEveryPoleIsSlower) {
  std::mt19937_64 rng(3);
  auto log_uniform = [&](double lo, double hi) {
    return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
  };
  int inside = 0, outside = 0;
  for (int i = 0; i < 20000; ++i) {
    const double k1d = log_uniform(0.1, 1e5), k2d = log_uniform(0.1, 1e3);
    const double alpha_d = i % 5 == 0 ? 0.0 : log_uniform(1e-2, 1e4);
    const double k1 = log_uniform(0.1, 1e5), k2 = log_uniform(0.1, 1e3);
    const std::vector<Complex> s =
        alpha_d > 0 ? Roots({alpha_d * k1d, k1 + alpha_d * k2d, k2 + alpha_d}) : Roots({k1, k2});
    double fastest = 0;
    for (const Complex& x : s) fastest = std::max(fastest, std::abs(x));
    const double W = fastest * log_uniform(0.5, 2);
    if (std::abs(W / fastest - 1) < 1e-6) continue;
    const double m =
        sim::schur_margin(control::bandwidth_polynomial(alpha_d, k1d, k2d, k1, k2, W, alpha_d > 0));
    EXPECT_EQ(m > 0, fastest < W) << "k1d " << k1d << " k2d " << k2d << " alpha_d " << alpha_d
                                  << " k1 " << k1 << " k2 " << k2 << " W " << W;
    (fastest < W ? inside : outside)++;
  }
  EXPECT_GT(inside, 5000);
  EXPECT_GT(outside, 5000);
}

double Constraint(const eval::Evaluation& e) {
  for (size_t i = 0; i < e.constraint_names.size(); ++i)
    if (e.constraint_names[i] == "bandwidth") return e.constraints[i];
  return std::nan("");
}

// With the gains held the loop's poles are those at the initial gains on every plant: the
// constraint is met just above the fastest and broken just below it, in the continuous reading
// of the continuous loop's, in the sampled one of the sampled loop's own (they differ by 9 %
// here); with learning its gradient is the finite difference of its value in either reading.
TEST(Bandwidth, TheConstraintHoldsEveryPoleOfEveryTrainingRunUnderTheLimit) {
  tune::TuneProblem tp = io::load_tune_problem(source_path("tests/data/tiny_tune.yaml"));
  const auto plants = eval::training_plants(tp.sim, tp.eval.uncertainty);
  const double h = tp.sim.settings.step;
  control::Design<double> d = Held();
  const auto sampled = control::sampled_poles(d, d.k1_0, d.k2_0, h, 0);
  const double continuous = control::continuous_poles(d, d.k1_0, d.k2_0).back().hz;
  const double own = sampled[control::own_poles(sampled, true) - 1].hz;
  ASSERT_GT(std::abs(own / continuous - 1), 0.05);
  for (sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
    SCOPED_TRACE(sim::to_string(mode));
    eval::EvalSpec spec = tp.eval;
    spec.objective.modes = {mode};
    spec.constraints.sampled_gain_margin = 0;
    const double fastest = mode == sim::Mode::kSampled ? own : continuous;
    for (double f : {0.99, 1.01}) {
      spec.constraints.bandwidth_hz = f * fastest;
      const double g = Constraint(eval::Evaluator(tp.sim, spec, plants, {}, 1).evaluate(d));
      EXPECT_EQ(g <= 0, f > 1) << f << " x the fastest pole: " << g;
    }
    spec.constraints.bandwidth_hz = 2.0;
    control::Design<double> learning = tp.sim.cases[0].design;
    const eval::Evaluator ev(tp.sim, spec, plants, {}, 1);
    const eval::Evaluation e = ev.evaluate(learning, true);
    const auto row = std::find(e.constraint_names.begin(), e.constraint_names.end(), "bandwidth") -
                     e.constraint_names.begin();
    ASSERT_LT(row, static_cast<long>(e.constraint_names.size()));
    ExpectGradientIsTheDifferenceQuotient(
        learning, e.constraint_gradients[row],
        [&](const auto& x) { return ev.evaluate(x).constraints[row]; });
  }
  EXPECT_TRUE(std::isnan(Constraint(eval::Evaluator(tp.sim, tp.eval, plants, {}, 1).evaluate(d))))
      << "none without constraints.bandwidth";
}

TEST(Bandwidth, IsReadFromTheProblemFileBelowTheNyquistFrequency) {
  const std::string text = ReadFile(source_path("tests/data/tiny_tune.yaml"));
  const std::string key = "constraints:\n";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  auto with = [&](const std::string& line) {
    std::string t = text;
    t.insert(at + key.size(), "  " + line + "\n");
    return t;
  };
  const std::string file = source_path("tests/data/x.yaml");
  EXPECT_EQ(io::load_tune_problem_text(with("bandwidth: {max_hz: 4.5}"), file)
                .eval.constraints.bandwidth_hz,
            4.5);
  const std::string nyquist = with("bandwidth: {max_hz: 10}");  // the step is 0.05 s
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_tune_problem_text(nyquist, file); }, file,
                                  PositionOf(nyquist, "max_hz: 10", 8), {"Nyquist", "10 Hz"}));
  const std::string typo = with("bandwidth: {max_hertz: 4}");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_tune_problem_text(typo, file); }, file,
                                  PositionOf(typo, "max_hertz"), {"max_hz"}));
}

// The at-bound advice: a stiffness on its upper bound may be widened only as far as the loop at
// the initial gains stays under the limit, and not at all when the training runs reached it.
TEST(Bandwidth, TheAtBoundAdviceNeverWidensPastTheBandwidth) {
  tune::TuneProblem tp = io::load_tune_problem(source_path("tests/data/tiny_tune.yaml"));
  tp.eval.constraints.bandwidth_hz = 3.0;
  control::Design<double> d = Held();
  d.k1d = tp.space.p[0].hi;  // on k1d's upper bound
  d.alpha1 = d.alpha2 = 1;   // inside their box; the initial loop does not depend on them
  tune::TuneResult r;
  r.designs = {d};
  r.case_names = {""};
  r.evaluations.resize(1);
  r.evaluations[0].constraint_names = {"bandwidth"};
  r.evaluations[0].constraints = {-0.3};
  const std::string line = io::at_bounds_line(tp, r);
  const std::string marker = "widen design.k1d.max to at most ";
  const size_t at = line.find(marker);
  ASSERT_NE(at, std::string::npos) << line;
  const double most = std::stod(line.substr(at + marker.size()));
  auto fastest = [&](double k1d) {  // tiny_tune has both readings: the faster one
    control::Design<double> x = d;
    x.k1d = k1d;
    const auto s = control::sampled_poles(x, x.k1_0, x.k2_0, tp.sim.settings.step, 0);
    return std::max(control::continuous_poles(x, x.k1_0, x.k2_0).back().hz,
                    s[control::own_poles(s, true) - 1].hz);
  };
  EXPECT_LT(fastest(most * 0.99), 3.0) << line;
  EXPECT_GT(fastest(most * 1.01), 3.0) << line;
  r.evaluations[0].constraints = {-1e-4};  // the training runs are at the limit
  EXPECT_NE(io::at_bounds_line(tp, r).find("k1d = 20 (upper; the loop is at its bandwidth"),
            std::string::npos)
      << io::at_bounds_line(tp, r);
}

}  // namespace
}  // namespace sltune::test

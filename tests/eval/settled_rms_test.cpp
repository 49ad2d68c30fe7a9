// constraints.settled_rms_relative: per (case, mode), the settled RMS error of the error vector,
// summed over the scored plants where both converge, over the reference gains' sum, minus the
// allowance; checked against the error read off the reference rollout's trace and its gradient
// against finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../test_util.hpp"
#include "sltune/eval/evaluator.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::test {
namespace {

tune::TuneProblem Tiny(double relative) {
  tune::TuneProblem p = io::load_tune_problem(source_path("tests/data/tiny_tune.yaml"));
  p.eval.constraints.settled_rms_relative = relative;
  return p;
}

double Constraint(const eval::Evaluation& e, const std::string& name) {
  const auto it = std::find(e.constraint_names.begin(), e.constraint_names.end(), name);
  EXPECT_NE(it, e.constraint_names.end()) << name;
  return it == e.constraint_names.end() ? NAN : e.constraints[it - e.constraint_names.begin()];
}

/// The RMS of the error vector over the samples from the settling time on, read off the trace.
double TraceSettledRms(const sim::Problem& p, int c, const control::Design<double>& d,
                       sim::Mode mode) {
  sim::Trace trace(0, 0);
  const auto r = sim::simulate(p, p.cases[c], d, mode, &trace);
  EXPECT_FALSE(r.diverged);
  const int n = p.dof();
  const auto cols = sim::trace_columns(p);
  double sum = 0;
  int samples = 0;
  for (int k = 0; k < trace.used; ++k) {
    if (trace.rows(k, 0) < p.settings.settling_time - 1e-9) continue;
    for (int i = 0; i < n; ++i) {
      const int q = static_cast<int>(
          std::find(cols.begin(), cols.end(), "q:" + p.coordinates()[i]) - cols.begin());
      const int ref = static_cast<int>(
          std::find(cols.begin(), cols.end(), "ref:" + p.coordinates()[i]) - cols.begin());
      const double e = trace.rows(k, ref) - trace.rows(k, q);
      sum += e * e;
    }
    ++samples;
  }
  return std::sqrt(sum / samples);
}

TEST(SettledRms, ConstraintIsTheTracesSettledErrorOverTheReferences) {
  const tune::TuneProblem p = Tiny(1.0);
  // The true plant alone: the constraint is one ratio of two trace RMS values, minus 1.
  eval::Evaluator ev(p.sim, p.eval, {{p.sim.truth, 1.0, "true"}});
  // The reference: the hold case's gains in both cases (the paper's Case I gains diverge on
  // this plant in the sampled implementation, where there is no ratio to take).
  const std::vector<control::Design<double>> reference(2, p.sim.cases[1].design);
  ev.set_reference(reference);
  control::Design<double> d = p.sim.cases[1].design;
  d.k1d = 2.0;  // a stiffer error response than the reference's
  d.alpha_d = 4.0;
  const eval::Evaluation e = ev.evaluate(d, true);
  for (size_t c = 0; c < p.sim.cases.size(); ++c)
    for (sim::Mode mode : p.eval.objective.modes) {
      const std::string m(sim::to_string(mode));
      SCOPED_TRACE(p.sim.cases[c].name + " " + m);
      const double want = TraceSettledRms(p.sim, static_cast<int>(c), d, mode) /
                              TraceSettledRms(p.sim, static_cast<int>(c), reference[c], mode) -
                          1.0;
      EXPECT_NEAR(Constraint(e, "settled_rms:" + p.sim.cases[c].name + ":" + m), want,
                  1e-9 * std::max(1.0, std::abs(want)));
    }
  // Its gradient is the finite difference of its value.
  const std::string name = "settled_rms:" + p.sim.cases[0].name + ":sampled";
  const auto row = std::find(e.constraint_names.begin(), e.constraint_names.end(), name) -
                   e.constraint_names.begin();
  ExpectGradientIsTheDifferenceQuotient(d, e.constraint_gradients[row], [&](const auto& x) {
    return ev.evaluate(x).constraints[row];
  });
  // None without the key.
  eval::Evaluator plain(p.sim, Tiny(0).eval, {{p.sim.truth, 1.0, "true"}});
  plain.set_reference(reference);
  const eval::Evaluation none = plain.evaluate(d);
  EXPECT_EQ(std::count_if(none.constraint_names.begin(), none.constraint_names.end(),
                          [](const std::string& s) { return s.rfind("settled_rms:", 0) == 0; }),
            0);
}

TEST(SettledRms, IsReadFromTheTuneFileAndMustBePositive) {
  const std::string text = ReadFile(source_path("tests/data/tiny_tune.yaml"));
  const std::string key = "constraints:\n";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  auto with = [&](const std::string& line) {
    std::string t = text;
    t.insert(at + key.size(), "  " + line + "\n");
    return t;
  };
  EXPECT_EQ(io::load_tune_problem_text(with("settled_rms_relative: 1.5"),
                                       source_path("tests/data/x.yaml"))
                .eval.constraints.settled_rms_relative,
            1.5);
  try {
    io::load_tune_problem_text(with("settled_rms_relative: -1"), source_path("tests/data/x.yaml"));
    ADD_FAILURE() << "a negative allowance was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("x.yaml:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sltune::test

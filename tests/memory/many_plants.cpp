// An evaluation of many plants in bounded memory: PROBLEM's cases cut to a 1 s horizon (memory,
// not time, is under test), COUNT plants drawn uniformly from its box, the problem's own gains
// as the reference, one evaluation of its start point. Prints the peak resident memory and
// eval::evaluation_bytes' estimate for the set; fails when the peak exceeds LIMIT_MB or the
// estimate (which the loader checks a sample set's count against), or the evaluation is not
// finite.
// Usage: many_plants PROBLEM COUNT LIMIT_MB
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sltune/sltune.hpp"

using namespace sltune;

namespace {
double peak_mb() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return static_cast<double>(r.ru_maxrss) / 1024.0;  // kB on Linux
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s PROBLEM COUNT LIMIT_MB\n", argv[0]);
    return 2;
  }
  tune::TuneProblem tp = io::load_tune_problem(argv[1]);
  const int count = std::stoi(argv[2]);
  const double limit = std::stod(argv[3]), before = peak_mb();
  tp.sim.settings.steps = static_cast<int>(std::lround(1.0 / tp.sim.settings.step));
  eval::Uncertainty u = tp.eval.uncertainty;
  u.validation = {{eval::Sampling::kUniform, count, 7, true}};
  const double estimate = eval::evaluation_bytes(tp.sim, count) / (1024.0 * 1024.0);
  eval::Evaluator ev(tp.sim, tp.eval, eval::validation_plants(tp.sim, u));
  ev.set_reference(eval::problem_gains(tp.sim).per_case);
  const eval::Evaluation e = ev.evaluate(tp.space.start, false, false);
  const double peak = peak_mb();
  std::printf(
      "%d plants, %d rollouts: objective %.6g, %d diverged; peak resident %.0f MB (%.0f MB "
      "before the plants), estimate %.0f MB, limit %.0f MB\n",
      count, ev.jobs(), e.objective, e.diverged, peak, before, estimate, limit);
  if (!std::isfinite(e.objective)) return std::fprintf(stderr, "FAIL: objective not finite\n"), 1;
  if (peak > limit) return std::fprintf(stderr, "FAIL: peak above the limit\n"), 1;
  if (peak > before + estimate)
    return std::fprintf(stderr, "FAIL: peak above eval::evaluation_bytes' estimate\n"), 1;
  return 0;
}

// Benchmarks of the hot loop: one rollout (double and Jet, both modes) and one evaluation of the
// robust problem's training set. Run: build/sltune_bench [--benchmark_filter=...].
#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include "sltune/sltune.hpp"

namespace {

using namespace sltune;

const tune::TuneProblem& robust() {
  static const tune::TuneProblem p =
      io::load_tune_problem(std::string(SLTUNE_SOURCE_DIR) + "/problems/ppr_robust.yaml");
  return p;
}

template <typename T>
void BM_Rollout(benchmark::State& state) {
  const sim::Problem& p = robust().sim;
  sim::SimSettings set = p.settings;
  set.mode = state.range(0) == 0 ? sim::Mode::kContinuous : sim::Mode::kSampled;
  const auto& truth = std::get<model::PprRobot>(p.truth);
  const auto& nominal = std::get<model::PprRobot>(p.nominal);
  const sim::Scenario& sc = p.cases[1];
  control::Design<T> d = sc.design.cast<T>();
  for (auto _ : state) benchmark::DoNotOptimize(sim::rollout(truth, nominal, sc, set, d));
  state.SetItemsProcessed(state.iterations() * set.steps);
  state.SetLabel(std::string(sim::to_string(set.mode)));
}
BENCHMARK_TEMPLATE(BM_Rollout, double)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Rollout, sim::Jet8)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_Evaluate(benchmark::State& state) {
  const tune::TuneProblem& tp = robust();
  eval::Evaluator ev(tp.sim, tp.eval, eval::training_plants(tp.sim, tp.eval.uncertainty), {},
                     static_cast<int>(state.range(0)));
  const bool gradient = state.range(1) != 0;
  for (auto _ : state) benchmark::DoNotOptimize(ev.evaluate(tp.space.start, gradient));
  state.SetItemsProcessed(state.iterations() * ev.jobs());
  state.SetLabel(std::to_string(ev.jobs()) + " rollouts" + (gradient ? " + gradient" : ""));
}
BENCHMARK(BM_Evaluate)->Args({1, 0})->Args({2, 0})->Args({2, 1})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

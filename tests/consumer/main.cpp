// Tunes a problem in a few lines through the installed library, as the CLI does (journal,
// outputs), then checks what it got: the gain file reads back to the tuned design bit for bit,
// that design meets every constraint and scores better than the start point on the training
// plants, scored afresh by an Evaluator of its own; a resume replays the journal to the same
// design; a stop asked for before the start ends the run interrupted, with its gains written.
// Usage: PROBLEM OUT_DIR; exit 0 when every check holds.
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <sltune/sltune.hpp>

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  sltune::tune::TuneProblem problem = sltune::load_tune_problem(argv[1]);
  problem.options.max_evals = 15;
  sltune::app::RunOptions run;
  run.out = argv[2];
  const sltune::tune::TuneResult result =
      sltune::app::run_tune(problem, problem.options, run).sets.at(0).result;
  std::printf("%s\n", result.brief().c_str());
  if (result.designs.size() != 1) return 1;

  auto same = [](const sltune::control::Design<double>& a,
                 const sltune::control::Design<double>& b) {
    bool equal = true;
    for (int k = 0; k < a.kSize; ++k)
      equal = equal && std::bit_cast<std::uint64_t>(a[k]) == std::bit_cast<std::uint64_t>(b[k]);
    return equal;
  };
  const std::string gains = run.out + "/gains.yaml";
  const auto tuned = *sltune::io::load_gains(gains, problem.sim).all;
  bool ok = same(tuned, result.designs[0]);
  std::printf("gain file holds the tuned design bit for bit: %s\n", ok ? "yes" : "NO");

  run.resume = true;
  const auto resumed = sltune::app::run_tune(problem, problem.options, run).sets.at(0).result;
  const bool replayed =
      same(resumed.designs.at(0), result.designs[0]) && resumed.evals == result.evals;
  std::printf("resumed from the journal to the same design: %s\n", replayed ? "yes" : "NO");

  const std::atomic<bool> stop{true};
  run.resume = false;
  run.overwrite = true;  // the finished tune's folder
  run.stop = &stop;
  const sltune::app::TuneRun stopped = sltune::app::run_tune(problem, problem.options, run);
  const bool interrupted = stopped.interrupted && stopped.sets.at(0).result.evals == 1 &&
                           sltune::io::load_gains(gains, problem.sim).all.has_value();
  std::printf("a stop before the start ends after one evaluation with gains written: %s\n",
              interrupted ? "yes" : "NO");

  std::vector<sltune::control::Design<double>> own;
  for (const auto& c : problem.sim.cases) own.push_back(c.design);
  const auto plants = sltune::eval::training_plants(problem.sim, problem.eval.uncertainty);
  sltune::Evaluator ev(problem.sim, problem.eval, plants);
  ev.set_reference(own);
  const sltune::eval::Evaluation start = ev.evaluate(problem.space.project(problem.space.start));
  const sltune::eval::Evaluation got = ev.evaluate(tuned);
  const bool feasible = got.feasible(sltune::tune::kFeasibilityTolerance);
  const bool better = got.objective < start.objective;
  std::printf("tuned: objective %.6g, start %.6g (%s), feasible %s\n", got.objective,
              start.objective, better ? "better" : "NOT BETTER", feasible ? "yes" : "NO");
  return ok && replayed && interrupted && feasible && better ? 0 : 1;
}

// Tunes a problem in a few lines through the installed library, then checks what it got:
// the gain file reads back to the tuned design bit for bit, and that design meets every
// constraint and scores better than the start point on the training plants, scored afresh by an
// Evaluator of its own. Usage: PROBLEM GAINS_OUT; exit 0 when every check holds.
#include <bit>
#include <cstdint>
#include <cstdio>
#include <sltune/sltune.hpp>

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  sltune::tune::TuneProblem problem = sltune::load_tune_problem(argv[1]);
  problem.options.max_evals = 15;
  const sltune::tune::TuneResult result = sltune::tune::tune(problem, problem.options);
  sltune::io::write_gains(argv[2], sltune::io::gains_from_result(problem, problem.options, result));
  std::printf("%s\n", result.brief().c_str());
  if (result.designs.size() != 1) return 1;

  const auto tuned = *sltune::io::load_gains(argv[2], problem.sim).all;
  bool ok = true;
  for (int k = 0; k < tuned.kSize; ++k)
    ok = ok && std::bit_cast<std::uint64_t>(tuned[k]) ==
                   std::bit_cast<std::uint64_t>(result.designs[0][k]);
  std::printf("gain file holds the tuned design bit for bit: %s\n", ok ? "yes" : "NO");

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
  return ok && feasible && better ? 0 : 1;
}

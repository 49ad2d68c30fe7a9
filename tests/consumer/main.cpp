// Tunes a problem in a few lines through the installed library: usage PROBLEM GAINS_OUT.
#include <sltune/sltune.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  sltune::tune::TuneProblem problem = sltune::load_tune_problem(argv[1]);
  problem.options.max_evals = 15;
  const sltune::tune::TuneResult result = sltune::tune::tune(problem, problem.options);
  sltune::io::write_gains(argv[2], sltune::io::gains_from_result(problem, problem.options, result));
  std::printf("%s\n", result.brief().c_str());
  return result.designs.size() == 1 ? 0 : 1;
}

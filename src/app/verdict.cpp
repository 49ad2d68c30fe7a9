#include "sltune/app/verdict.hpp"

namespace sltune::app {

eval::Verdict verdict(const tune::TuneProblem& problem, const tune::TuneResult& r, int threads) {
  eval::LabelledGains tuned{"tuned", {}};
  for (const auto& c : problem.sim.cases) {
    const control::Design<double>* d = &r.designs.front();
    for (size_t i = 0; i < r.designs.size(); ++i)
      if (r.case_names[i] == c.name) d = &r.designs[i];
    tuned.per_case.push_back(*d);
  }
  eval::Verdict v;
  v.comparisons = eval::compare_standard(problem.sim, problem.eval,
                                         {tuned, eval::problem_gains(problem.sim)}, threads);
  v.adoption = eval::adoption(v.comparisons, 0, problem.eval.constraints);
  return v;
}

}  // namespace sltune::app

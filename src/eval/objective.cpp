#include "sltune/eval/objective.hpp"

#include <sstream>

namespace sltune::eval {

std::string Aggregation::text() const {
  std::ostringstream s;
  switch (kind) {
    case AggKind::kMean: return "mean";
    case AggKind::kWorst: return "worst";
    case AggKind::kCvar: s << "cvar:" << param; break;
    case AggKind::kMeanStd: s << "mean_std:" << param; break;
  }
  return s.str();
}

double case_scale(const sim::Problem& problem, const sim::Scenario& sc,
                  const std::vector<double>& w) {
  const double h = problem.settings.step;
  const int K = problem.settings.steps;
  double total = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    double prev = 0, sum = 0;
    for (int k = 0; k <= K; ++k) {
      double r, rd, rdd;
      sc.reference[i].eval(k * h, r, rd, rdd);
      const double e2 = (r - sc.q0[i]) * (r - sc.q0[i]);
      if (k > 0) sum += 0.5 * h * (prev + e2);
      prev = e2;
    }
    total += w[i] * sum;
  }
  return total > 0 ? total : 1.0;
}

}  // namespace sltune::eval

// Ceres back-end: nonlinear least squares on the stacked, weighted tracking-error and effort
// residuals of every (case, mode, plant) rollout, with exact Jacobians from ceres::Jet through
// the RK4 rollout (Evaluator::residuals). Bounds are Ceres parameter bounds in x space.
// Condition (21) is kept by an inverse barrier residual sqrt(mu) s / (m(x) - margin); a step
// that leaves the region makes the cost fail to evaluate, so the trust region shrinks.
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

#include "backend.hpp"

namespace sltune::tune::detail {
namespace {

constexpr int kD = control::Design<double>::kSize;
class RolloutsCost : public ceres::CostFunction {
 public:
  explicit RolloutsCost(Search& search) : search_(search) {
    set_num_residuals(search.evaluator.num_residuals());
    mutable_parameter_block_sizes()->push_back(search.n());
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* x = params[0];
    const control::Design<double> d = search_.space.from_x(x);
    double* J = jacobians != nullptr ? jacobians[0] : nullptr;
    search_.evaluator.residuals(d, residuals, J);  // columns: the free parameters, in design units
    if (J == nullptr) return true;
    const int n = search_.n();
    std::vector<double> scale(n);  // chain rule to x space, column by column, in place
    for (int j = 0; j < n; ++j) scale[j] = search_.space.dvalue_dx(j, d);
    for (size_t r = 0; r < static_cast<size_t>(num_residuals()); ++r)
      for (int j = 0; j < n; ++j) J[r * n + j] *= scale[j];
    return true;
  }

 private:
  Search& search_;
};

class Condition21Barrier : public ceres::CostFunction {
 public:
  Condition21Barrier(Search& search, double margin) : search_(search), margin_(margin) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(search.n());
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    using Jet = sim::Jet8;
    const control::Design<double> d = search_.space.from_x(params[0]);
    control::Design<Jet> dj = d.cast<Jet>();
    for (int k = 0; k < kD; ++k) dj[k].v[k] = 1.0;
    const Jet gap = control::condition21_margin(dj, dj.k1_0, dj.k2_0) - margin_;
    if (!(gap.a > 0)) return false;
    const double s = std::sqrt(kMu) * std::max(1.0, margin_);
    const Jet r = s / gap;
    residuals[0] = r.a;
    if (jacobians != nullptr && jacobians[0] != nullptr)
      search_.to_x_gradient(std::vector<double>(r.v.data(), r.v.data() + kD), params[0],
                            jacobians[0]);
    return true;
  }

 private:
  static constexpr double kMu = 1e-6;
  Search& search_;
  double margin_;
};

class Monitor : public ceres::IterationCallback {
 public:
  Monitor(Search& search, const double* x) : search_(search), x_(x) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    search_.evaluate(x_, false);  // scores the current point with the true aggregation
    return search_.stopped() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  Search& search_;
  const double* x_;
};

std::string run_ceres(Search& search, const Stage&, const std::vector<double>& x0,
                      int max_iterations) {
  const int n = search.n();
  std::vector<double> x = x0;
  const auto lo = search.space.lower(), hi = search.space.upper();
  for (int j = 0; j < n; ++j) x[j] = std::clamp(x[j], lo[j], hi[j]);
  {
    // Ceres cannot start outside the barrier's domain.
    double r = 0;
    const double* p[] = {x.data()};
    if (!Condition21Barrier(search, search.condition21_margin).Evaluate(p, &r, nullptr))
      return "start point violates condition (21) with the required margin; Ceres needs a "
             "feasible start (run an NLopt stage first)";
  }
  // Ceres keeps bounds by truncating steps, which zig-zags slowly along a bound the optimum
  // presses on. So: solve, hold the parameters that ended on a bound there, solve again (an
  // active set), until no new parameter reaches a bound.
  std::vector<int> held;
  std::string ended;
  int iterations = 0;
  for (int pass = 0; pass <= n && iterations < max_iterations && !search.stopped(); ++pass) {
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    problem.AddResidualBlock(new RolloutsCost(search), nullptr, x.data());
    problem.AddResidualBlock(new Condition21Barrier(search, search.condition21_margin), nullptr,
                             x.data());
    for (int j = 0; j < n; ++j) {
      problem.SetParameterLowerBound(x.data(), j, lo[j]);
      problem.SetParameterUpperBound(x.data(), j, hi[j]);
    }
    if (static_cast<int>(held.size()) == n) break;
    if (!held.empty()) problem.SetManifold(x.data(), new ceres::SubsetManifold(n, held));
    Monitor monitor(search, x.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = max_iterations - iterations;
    so.function_tolerance = search.options.ftol_rel;
    so.parameter_tolerance = search.options.xtol_rel;
    so.num_threads = 1;  // the cost function runs its rollouts in parallel itself
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.update_state_every_iteration = true;
    so.callbacks.push_back(&monitor);
    if (search.options.time_limit > 0) so.max_solver_time_in_seconds = search.options.time_limit;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    iterations += static_cast<int>(summary.iterations.size());
    ended = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " +
            summary.message;
    const size_t before = held.size();
    for (int j = 0; j < n; ++j) {
      const double tol = 1e-9 * std::max(1.0, std::abs(x[j]));
      const bool at_bound = x[j] <= lo[j] + tol || x[j] >= hi[j] - tol;
      if (at_bound && std::find(held.begin(), held.end(), j) == held.end()) held.push_back(j);
    }
    if (held.size() == before || summary.termination_type == ceres::FAILURE ||
        summary.termination_type == ceres::USER_FAILURE)
      break;
    std::sort(held.begin(), held.end());
  }
  search.evaluate(x.data(), false);
  return ended + (held.empty() ? "" : " (" + std::to_string(held.size()) + " on bounds)");
}

std::string syntax() { return "ceres"; }

/// Ceres is one algorithm: the stage is "ceres" alone.
bool knows(const std::string& algorithm) { return algorithm.empty(); }

/// Why Ceres cannot minimise `spec`, or "": it minimises sums of squares (aggregate and combine
/// `mean`) and keeps no constraint along the run.
std::string ceres_error(const eval::EvalSpec& spec) {
  const eval::Objective& o = spec.objective;
  const std::string squares = "Ceres minimises sums of squares and supports only ";
  if (!o.aggregation.is_sum_of_squares())
    return squares + "objective.aggregate: mean, not " + o.aggregation.text() +
           "; use an NLopt optimiser";
  if (o.worst_case)
    return squares + "objective.combine: mean, not " + (o.dominance ? "dominance" : "worst") +
           "; use an NLopt optimiser";
  if (spec.constraints.condition21_along_run)
    return "Ceres does not support constraints.condition21_along_run; use an NLopt optimiser";
  if (spec.constraints.bandwidth_hz > 0)
    return "Ceres does not support constraints.bandwidth; use an NLopt optimiser";
  return "";
}

/// A trust region on exact Jacobians: a local search that follows the gradient.
std::string classify(Stage& stage) {
  stage.uses_gradient = true;
  return "";
}

}  // namespace

const Backend kCeresBackend{"ceres", syntax, knows, classify, ceres_error, run_ceres};

}  // namespace sltune::tune::detail

// NLopt back-end. Condition (21) and the other constraints are NLopt inequality constraints;
// algorithms that take only bounds (BOBYQA, DIRECT, CRS, ...) run inside AUGLAG. The objective
// is always finite (diverged rollouts carry a finite penalty), since NLopt cannot skip a point.
#include <nlopt.hpp>

#include <cmath>
#include <set>

#include "run.hpp"

namespace sltune::tune::detail {
namespace {

bool takes_constraints(nlopt::algorithm a) {
  static const std::set<nlopt::algorithm> kWith{
      nlopt::LN_COBYLA, nlopt::LD_SLSQP, nlopt::LD_MMA,  nlopt::LD_CCSAQ,
      nlopt::GN_ISRES,  nlopt::GN_AGS,   nlopt::GN_ORIG_DIRECT, nlopt::GN_ORIG_DIRECT_L};
  return kWith.count(a) > 0;
}

double finite(double v) { return std::isfinite(v) ? v : 1e30; }

double objective(unsigned n, const double* x, double* grad, void* data) {
  Run& run = *static_cast<Run*>(data);
  if (run.stopped()) throw nlopt::forced_stop();
  const eval::Evaluation& e = run.evaluate(x, grad != nullptr);
  if (grad != nullptr) {
    run.to_x_gradient(e.gradient, x, grad);
    for (unsigned j = 0; j < n; ++j) grad[j] = finite(grad[j]);
  }
  return finite(e.objective);
}

void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                 void* data) {
  Run& run = *static_cast<Run*>(data);
  if (run.stopped()) throw nlopt::forced_stop();
  const eval::Evaluation& e = run.evaluate(x, grad != nullptr);
  for (unsigned i = 0; i < m; ++i) {
    result[i] = finite(e.constraints[i]);
    if (grad != nullptr) {
      run.to_x_gradient(e.constraint_gradients[i], x, grad + i * n);
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = finite(grad[i * n + j]);
    }
  }
}

std::string result_text(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval reached";
    case nlopt::MAXTIME_REACHED: return "time limit reached";
    case nlopt::ROUNDOFF_LIMITED: return "roundoff limited";
    case nlopt::FORCED_STOP: return "stopped by user";
    default: return "failure " + std::to_string(static_cast<int>(r));
  }
}

}  // namespace

std::string run_nlopt(Run& run, const std::string& name, const std::vector<double>& x0,
                      int max_evals) {
  const auto alg = static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(name.c_str()));
  const unsigned n = static_cast<unsigned>(run.n());
  const TuneOptions& o = run.opt;
  nlopt::srand(o.seed + static_cast<unsigned long>(run.stage));
  const bool direct = takes_constraints(alg);
  nlopt::opt opt(direct ? alg : nlopt::AUGLAG, n);
  if (!direct) {
    nlopt::opt local(alg, n);
    local.set_xtol_rel(o.xtol_rel);
    local.set_ftol_rel(o.ftol_rel);
    local.set_maxeval(std::max(10, max_evals / 4));
    opt.set_local_optimizer(local);
  }
  opt.set_lower_bounds(run.space.lower());
  opt.set_upper_bounds(run.space.upper());
  opt.set_min_objective(objective, &run);
  const unsigned m = static_cast<unsigned>(run.evaluate(x0.data(), false).constraints.size());
  opt.add_inequality_mconstraint(constraints, &run, std::vector<double>(m, kFeasTol / 10));
  opt.set_xtol_rel(o.xtol_rel);
  opt.set_ftol_rel(o.ftol_rel);
  opt.set_maxeval(max_evals);
  if (o.time_limit > 0) opt.set_maxtime(o.time_limit);
  std::vector<double> x = x0;
  const auto lo = run.space.lower(), hi = run.space.upper();
  for (unsigned j = 0; j < n; ++j) x[j] = std::clamp(x[j], lo[j], hi[j]);
  // NLopt's default first step (a quarter of the box) overshoots into diverging gains; start
  // with a step of about 30 % on log-scaled parameters (a tenth of the range otherwise).
  std::vector<double> step(n);
  const std::vector<int> free = run.space.free();
  for (unsigned j = 0; j < n; ++j) step[j] = run.space.p[free[j]].log ? 0.3 : 0.1 * (hi[j] - lo[j]);
  opt.set_initial_step(step);
  double f = 0;
  try {
    return result_text(opt.optimize(x, f));
  } catch (const nlopt::forced_stop&) {
    return "stopped by user";
  } catch (const nlopt::roundoff_limited&) {
    return "roundoff limited";
  } catch (const std::exception& e) {
    return std::string("failed: ") + e.what();
  }
}

}  // namespace sltune::tune::detail

namespace sltune::tune {

bool nlopt_known(const std::string& name) {
  return static_cast<int>(nlopt_algorithm_from_string(name.c_str())) >= 0;
}

}  // namespace sltune::tune

// NLopt back-end. Condition (21) and the other constraints are NLopt inequality constraints;
// algorithms that take only bounds (BOBYQA, DIRECT, CRS, ...) run inside AUGLAG. The objective
// is always finite (diverged rollouts carry a finite penalty), since NLopt cannot skip a point.
#include <nlopt.hpp>

#include <cmath>
#include <map>

#include "run.hpp"

namespace sltune::tune::detail {
namespace {

// The algorithms this back-end runs, each with whether it takes the inequality constraints itself;
// the others run as AUGLAG's local optimiser, so they must keep to the bounds and need no
// sub-optimiser of their own. Left out: AUGLAG and MLSL in all their forms (they nest a
// sub-optimiser: inside AUGLAG they fail or crash), LN_NEWUOA (ignores the bounds; use
// LN_NEWUOA_BOUND), GD_STOGO, GD_STOGO_RAND and GN_AGS (C++ parts that the C library linked here
// lacks) and LD_LBFGS_NOCEDAL (not implemented by NLopt).
const std::map<nlopt::algorithm, bool>& algorithms() {
  static const std::map<nlopt::algorithm, bool> k{
      {nlopt::GN_DIRECT, false},         {nlopt::GN_DIRECT_L, false},
      {nlopt::GN_DIRECT_L_RAND, false},  {nlopt::GN_DIRECT_NOSCAL, false},
      {nlopt::GN_DIRECT_L_NOSCAL, false}, {nlopt::GN_DIRECT_L_RAND_NOSCAL, false},
      {nlopt::GN_ORIG_DIRECT, true},     {nlopt::GN_ORIG_DIRECT_L, true},
      {nlopt::LD_LBFGS, false},          {nlopt::LN_PRAXIS, false},
      {nlopt::LD_VAR1, false},           {nlopt::LD_VAR2, false},
      {nlopt::LD_TNEWTON, false},        {nlopt::LD_TNEWTON_RESTART, false},
      {nlopt::LD_TNEWTON_PRECOND, false}, {nlopt::LD_TNEWTON_PRECOND_RESTART, false},
      {nlopt::GN_CRS2_LM, false},        {nlopt::LD_MMA, true},
      {nlopt::LN_COBYLA, true},          {nlopt::LN_NEWUOA_BOUND, false},
      {nlopt::LN_NELDERMEAD, false},     {nlopt::LN_SBPLX, false},
      {nlopt::LN_BOBYQA, false},         {nlopt::GN_ISRES, true},
      {nlopt::LD_SLSQP, true},           {nlopt::LD_CCSAQ, true},
      {nlopt::GN_ESCH, false}};
  return k;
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
  const bool direct = algorithms().at(alg);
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

const std::vector<std::string>& nlopt_supported() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : detail::algorithms())
      out.emplace_back(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(entry.first)));
    return out;
  }();
  return names;
}

}  // namespace sltune::tune

// NLopt back-end. Condition (21) and the other constraints are NLopt inequality constraints;
// algorithms that take only bounds (BOBYQA, DIRECT, CRS, ...) run inside AUGLAG. The objective
// is always finite (diverged rollouts carry a finite penalty), since NLopt cannot skip a point.
#include <algorithm>
#include <cmath>
#include <map>
#include <nlopt.hpp>

#include "backend.hpp"

namespace sltune::tune::detail {
namespace {

// The algorithms this back-end runs, each with whether it takes the inequality constraints itself;
// the others run as AUGLAG's local optimiser, so they must keep to the bounds and need no
// sub-optimiser of their own. Left out: AUGLAG and MLSL in all their forms (they nest a
// sub-optimiser: inside AUGLAG they fail or crash), LN_NEWUOA and LN_NEWUOA_BOUND (the first
// ignores the bounds; the second steps far outside them too, 46 on a box [-2.3, 3.0] measured,
// and AUGLAG's next round then fails with "invalid argument": use LN_BOBYQA, Powell's successor
// for bounds), GD_STOGO, GD_STOGO_RAND and GN_AGS (C++ parts that the C library linked here
// lacks) and LD_LBFGS_NOCEDAL (not implemented by NLopt).
const std::map<nlopt::algorithm, bool>& algorithms() {
  // clang-format off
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
      {nlopt::LN_COBYLA, true},          {nlopt::LN_NELDERMEAD, false},
      {nlopt::LN_SBPLX, false},
      {nlopt::LN_BOBYQA, false},         {nlopt::GN_ISRES, true},
      {nlopt::LD_SLSQP, true},           {nlopt::LD_CCSAQ, true},
      {nlopt::GN_ESCH, false}};
  // clang-format on
  return k;
}

double finite(double v) { return std::isfinite(v) ? v : 1e30; }

double objective(unsigned n, const double* x, double* grad, void* data) {
  Search& search = *static_cast<Search*>(data);
  if (search.stopped() || search.stalled()) throw nlopt::forced_stop();
  const eval::Evaluation& e = search.evaluate(x, grad != nullptr);
  if (grad != nullptr) {
    search.to_x_gradient(e.gradient, x, grad);
    for (unsigned j = 0; j < n; ++j) grad[j] = finite(search.objective_scale * grad[j]);
  }
  return finite(search.objective_scale * e.objective);
}

/// The constraints g(x) <= 0 of the design, and in the epigraph form (x has one more entry, t,
/// after the design's) the terms of the objective: term_k(x) - t <= 0.
void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                 void* data) {
  Search& search = *static_cast<Search*>(data);
  if (search.stopped() || search.stalled()) throw nlopt::forced_stop();
  const bool epigraph = static_cast<int>(n) == search.n() + 1;
  const eval::Evaluation& e = search.evaluate(x, grad != nullptr);
  const unsigned mc = static_cast<unsigned>(e.constraints.size());
  for (unsigned i = 0; i < m; ++i) {
    const bool term = i >= mc;
    const double s = term ? search.objective_scale : 1.0;
    result[i] = finite(term ? s * e.terms[i - mc] - x[n - 1] : e.constraints[i]);
    if (grad == nullptr) continue;
    double* g = grad + i * n;
    search.to_x_gradient(term ? e.term_gradients[i - mc] : e.constraint_gradients[i], x, g);
    for (unsigned j = 0; j < static_cast<unsigned>(search.n()); ++j) g[j] = finite(s * g[j]);
    if (epigraph) g[n - 1] = term ? -1.0 : 0.0;
  }
}

/// The epigraph objective: t, the last entry of x.
double epigraph_objective(unsigned n, const double* x, double* grad, void* data) {
  const Search& search = *static_cast<Search*>(data);
  if (search.stopped() || search.stalled()) throw nlopt::forced_stop();
  if (grad != nullptr) {
    std::fill(grad, grad + n, 0.0);
    grad[n - 1] = 1.0;
  }
  return x[n - 1];
}

std::string result_text(nlopt::result r) {
  // clang-format off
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
  // clang-format on
}

std::string run_nlopt(Search& search, const Stage& stage, const std::vector<double>& x0,
                      int max_evals) {
  const auto alg =
      static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(stage.algorithm.c_str()));
  const unsigned nd = static_cast<unsigned>(search.n());
  const TuneOptions& o = search.options;
  nlopt::srand(search.seed + static_cast<unsigned long>(search.stage));
  std::vector<double> x = x0, lo = search.space.lower(), hi = search.space.upper();
  for (unsigned j = 0; j < nd; ++j) x[j] = std::clamp(x[j], lo[j], hi[j]);
  const eval::Evaluation& e0 = search.evaluate(x.data(), false);
  const unsigned mc = static_cast<unsigned>(e0.constraints.size());
  // The optimiser sees the objective scaled to about 1 at the start: what an algorithm takes as
  // a small or large change (MMA's conservative models, say) should not depend on the units.
  search.objective_scale = std::isfinite(e0.objective) && std::abs(e0.objective) > 1e-12
                               ? 1.0 / std::abs(e0.objective)
                               : 1.0;
  // A local search minimises a largest-of-terms objective (combine: worst) in epigraph form,
  // min t subject to term_k(x) <= t: a linear objective and smooth constraints instead of the
  // kinks of a max, on which COBYLA's linear models and SLSQP's quadratic ones stall. A global
  // search keeps the max (t would be one more dimension to sample).
  const bool epigraph = !e0.terms.empty() && !stage.global;
  const unsigned n = nd + (epigraph ? 1 : 0),
                 m = mc + (epigraph ? static_cast<unsigned>(e0.terms.size()) : 0);
  // NLopt's default first step (a quarter of the box) overshoots into diverging gains; start
  // with a step of about 30 % on log-scaled parameters (a tenth of the range otherwise).
  std::vector<double> step(nd);
  const std::vector<int> free = search.space.free();
  for (unsigned j = 0; j < nd; ++j)
    step[j] = search.space.p[free[j]].log ? 0.3 : 0.1 * (hi[j] - lo[j]);
  if (epigraph) {
    const double t0 = search.objective_scale * *std::max_element(e0.terms.begin(), e0.terms.end());
    x.push_back(t0);
    lo.push_back(0.0);
    hi.push_back(std::max(1.0, 4.0 * t0));
    step.push_back(0.1 * std::max(t0, 1e-3));
  }
  const bool direct = algorithms().at(alg);
  nlopt::opt opt(direct ? alg : nlopt::AUGLAG, n);
  if (!direct) {
    nlopt::opt local(alg, n);
    local.set_xtol_rel(o.xtol_rel);
    local.set_ftol_rel(o.ftol_rel);
    local.set_maxeval(std::max(10, max_evals / 4));
    opt.set_local_optimizer(local);
  }
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  if (epigraph)
    opt.set_min_objective(epigraph_objective, &search);
  else
    opt.set_min_objective(objective, &search);
  opt.add_inequality_mconstraint(constraints, &search, std::vector<double>(m, kFeasTol / 10));
  opt.set_xtol_rel(o.xtol_rel);
  opt.set_ftol_rel(o.ftol_rel);
  opt.set_maxeval(max_evals);
  if (o.time_limit > 0) opt.set_maxtime(o.time_limit);
  opt.set_initial_step(step);
  double f = 0;
  try {
    return result_text(opt.optimize(x, f));
  } catch (const nlopt::forced_stop&) {
    if (search.stalled())
      return "stalled (no gain over the last " + std::to_string(o.stall_evals) + " evaluations)";
    return "stopped by user";
  } catch (const nlopt::roundoff_limited&) {
    return "roundoff limited";
  } catch (const std::exception& e) {
    return std::string("failed: ") + e.what();
  }
}

std::string syntax() {
  std::string all;
  for (const auto& a : nlopt_supported()) all += (all.empty() ? "" : ", ") + a;
  return "nlopt:NAME with NAME one of " + all;
}

/// An algorithm's name says its kind: G(lobal) or L(ocal), then N(o derivative) or D(erivative).
std::string classify(Stage& stage) {
  const auto& supported = nlopt_supported();
  if (std::find(supported.begin(), supported.end(), stage.algorithm) == supported.end())
    return "NLopt algorithm '" + stage.text +
           "' is not supported (it needs a sub-optimiser of its own, ignores bounds or is not in "
           "this NLopt build)";
  stage.global = stage.algorithm[0] == 'G';
  stage.uses_gradient = stage.algorithm[1] == 'D';
  stage.smooth_constraint_models = stage.algorithm == "LD_MMA" || stage.algorithm == "LD_CCSAQ";
  return "";
}

}  // namespace

const Backend kNloptBackend{"nlopt", syntax, nlopt_known, classify, nullptr, run_nlopt};

bool nlopt_known(const std::string& name) {
  return static_cast<int>(nlopt_algorithm_from_string(name.c_str())) >= 0;
}

const std::vector<std::string>& nlopt_supported() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : algorithms())
      out.emplace_back(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(entry.first)));
    return out;
  }();
  return names;
}

}  // namespace sltune::tune::detail

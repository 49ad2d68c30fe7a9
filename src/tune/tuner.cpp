#include "sltune/tune/tuner.hpp"

#include <boost/random/sobol.hpp>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "run.hpp"
#include "sltune/error.hpp"

namespace sltune::tune {
namespace detail {

Run::Run(const eval::Evaluator& e, const DesignSpace& s, const TuneOptions& o,
         const ProgressFn& progress, const std::atomic<bool>* stop, int* evals_total, int budget,
         std::chrono::steady_clock::time_point t0)
    : ev(e), space(s), opt(o), progress_(progress), stop_(stop), evals_total_(evals_total),
      budget_(budget), t0_(t0) {}

const eval::Evaluation& Run::evaluate(const double* x, bool gradient) {
  const std::vector<double> xv(x, x + n());
  if (xv == cached_x_ && (cached_grad_ || !gradient)) return cached_;
  cached_ = ev.evaluate(space.from_x(x), gradient);
  cached_x_ = xv;
  cached_grad_ = gradient;
  ++*evals_total_;
  double violation = 0;
  for (double g : cached_.constraints) violation = std::max(violation, g);
  const bool feasible = violation <= kFeasTol;
  const bool better = !has_best || (feasible && !best_feasible) ||
                      (feasible == best_feasible &&
                       (feasible ? cached_.objective < best_value : violation < best_violation));
  if (better) {
    has_best = true;
    best_x = xv;
    best_value = cached_.objective;
    best_violation = violation;
    best_feasible = feasible;
    best_eval = cached_;
  }
  history.push_back({*evals_total_, stage, cached_.objective, violation, best_value, feasible});
  if (progress_) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    progress_({stage_name, *evals_total_, budget_, best_value, best_feasible, best_violation,
               elapsed});
  }
  return cached_;
}

void Run::to_x_gradient(const std::vector<double>& dg, const double* x, double* out) const {
  const control::Design<double> d = space.from_x(x);
  const std::vector<int> f = space.free();
  for (size_t j = 0; j < f.size(); ++j) out[j] = dg[f[j]] * space.dvalue_dx(static_cast<int>(j), d);
}

}  // namespace detail

bool TuneResult::feasible() const {
  for (const auto& e : evaluations)
    if (!e.feasible(detail::kFeasTol)) return false;
  return !evaluations.empty();
}

std::string TuneResult::brief() const {
  std::ostringstream s;
  s << (interrupted ? "interrupted: " : "") << "objective";
  for (double o : objectives) s << " " << o;
  s << ", " << evals << " evaluations in " << seconds << " s, "
    << (feasible() ? "all constraints met" : "CONSTRAINTS VIOLATED");
  return s.str();
}

namespace {

bool is_local(const std::string& stage) {
  return stage == "ceres" || stage.rfind("nlopt:LN_", 0) == 0 || stage.rfind("nlopt:LD_", 0) == 0;
}

/// Start points of a local stage: the best point so far, then Sobol points of the box.
std::vector<std::vector<double>> starts(const DesignSpace& space, const std::vector<double>& x0,
                                        int count, std::uint64_t seed) {
  std::vector<std::vector<double>> out{x0};
  const auto lo = space.lower(), hi = space.upper();
  const std::vector<double> u = eval::unit_points(eval::Sampling::kSobol, count - 1,
                                                  static_cast<int>(lo.size()), seed);
  for (int i = 0; i + 1 < count; ++i) {
    std::vector<double> x(lo.size());
    for (size_t j = 0; j < lo.size(); ++j) x[j] = lo[j] + (hi[j] - lo[j]) * u[i * lo.size() + j];
    out.push_back(x);
  }
  return out;
}

}  // namespace

TuneResult tune(const TuneProblem& problem, const TuneOptions& options, const ProgressFn& progress,
                const std::atomic<bool>* stop) {
  options.validate(problem.space, problem.eval, problem.sim.source);
  const auto t0 = std::chrono::steady_clock::now();
  const sim::Problem& sp = problem.sim;
  const auto& unc = problem.eval.uncertainty;
  const std::vector<eval::PlantSample> plants = eval::training_plants(sp, unc);

  std::vector<std::vector<int>> groups;
  if (options.per_case)
    for (size_t c = 0; c < sp.cases.size(); ++c) groups.push_back({static_cast<int>(c)});
  else
    groups.push_back({});

  std::vector<control::Design<double>> own;
  for (const auto& c : sp.cases) own.push_back(c.design);

  TuneResult result;
  result.stages = options.stages;
  int evals = 0;
  const int budget = static_cast<int>(groups.size() * options.stages.size()) * options.max_evals;
  for (const auto& group : groups) {
    eval::Evaluator ev(sp, problem.eval, plants, group, options.threads);
    ev.set_gradient_parameters(problem.space.free());
    ev.set_reference(own);
    DesignSpace space = problem.space;
    const int first = group.empty() ? 0 : group[0];
    space.start = space.project(space.start_given ? space.start : sp.cases[first].design);
    detail::Run run(ev, space, options, progress, stop, &evals, budget, t0);
    run.condition21_margin = problem.eval.constraints.condition21_margin;
    std::vector<double> x = space.to_x(space.start);
    run.stage_name = "start";
    run.evaluate(x.data(), false);
    for (size_t s = 0; s < options.stages.size() && !run.stopped(); ++s) {
      const std::string& stage = options.stages[s];
      run.stage = static_cast<int>(s);
      run.stage_name = stage;
      const int n_starts = is_local(stage) ? options.multistart : 1;
      const int per_start = std::max(1, options.max_evals / n_starts);
      std::string term;
      for (const auto& x0 : starts(space, run.best_x, n_starts, options.seed + s)) {
        if (run.stopped()) break;
        term = stage == "ceres" ? detail::run_ceres(run, x0, per_start)
                                : detail::run_nlopt(run, stage.substr(6), x0, per_start);
      }
      result.terminations.push_back(stage + ": " + term);
    }
    result.case_names.push_back(group.empty() ? "" : sp.cases[first].name);
    result.designs.push_back(space.from_x(run.best_x.data()));
    result.objectives.push_back(run.best_value);
    result.evaluations.push_back(run.best_eval);
    result.history.push_back(run.history);
    result.interrupted = result.interrupted || run.stopped();
    result.rollouts += ev.rollouts();
  }
  result.evals = evals;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace sltune::tune

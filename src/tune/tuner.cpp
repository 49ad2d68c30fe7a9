#include "sltune/tune/tuner.hpp"

#include <boost/random/sobol.hpp>
#include <algorithm>
#include <memory>
#include <optional>
#include <cmath>
#include <sstream>

#include "run.hpp"
#include "sltune/error.hpp"

namespace sltune::tune {
namespace detail {

Run::Run(const eval::Evaluator& e, const DesignSpace& s, const TuneOptions& o,
         const ProgressFn& progress, const std::atomic<bool>* stop, int* evals_total, int budget,
         std::chrono::steady_clock::time_point t0, EvaluationLog* log)
    : ev(e), space(s), opt(o), progress_(progress), stop_(stop), evals_total_(evals_total),
      budget_(budget), t0_(t0), log_(log) {}

/// The largest constraint value of `e` (<= 0 when every constraint is met).
double violation(const eval::Evaluation& e) {
  double v = 0;
  for (double g : e.constraints) v = std::max(v, g);
  return v;
}

const eval::Evaluation& Run::evaluate(const double* x, bool gradient) {
  const std::vector<double> xv(x, x + n());
  if (xv == cached_x_ && (cached_grad_ || !gradient)) return cached_;
  const eval::Evaluation* replayed = nullptr;
  if (log_ != nullptr && log_failure == nullptr) {
    try {
      replayed = log_->replay(*evals_total_ + 1, xv, gradient);
    } catch (...) {  // a record at another point, or unreadable
      log_failure = std::current_exception();
    }
  }
  if (replayed != nullptr) {
    cached_ = *replayed;
  } else {
    cached_ = ev.evaluate(space.from_x(x), gradient, false);
    if (log_ != nullptr && log_failure == nullptr) {
      try {
        log_->record(*evals_total_ + 1, stage, xv, gradient, cached_);
      } catch (...) {  // a full disk, say
        log_failure = std::current_exception();
      }
    }
  }
  cached_x_ = xv;
  cached_grad_ = gradient;
  ++*evals_total_;
  const double violation = detail::violation(cached_);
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
    best_gradient_ = gradient;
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

void Run::complete_best() {
  if (!best_eval.jobs.empty()) return;
  best_eval = ev.evaluate(space.from_x(best_x.data()), best_gradient_);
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

/// Runs `stages` (indices into options.stages) on `run`, each from the best point so far;
/// returns how each ended.
std::vector<std::string> run_stages(detail::Run& run, const TuneOptions& options,
                                    const std::vector<int>& stages, const std::string& prefix) {
  std::vector<std::string> ends;
  for (int s : stages) {
    if (run.stopped()) break;
    const std::string& stage = options.stages[s];
    run.stage = s;
    run.stage_name = prefix + stage;
    const int n_starts = is_local(stage) ? options.multistart : 1;
    const int per_start = std::max(1, options.max_evals / n_starts);
    std::string term;
    for (const auto& x0 : starts(run.space, run.best_x, n_starts, run.seed + s)) {
      // A local search that stops short of its budget with the best point still infeasible
      // (COBYLA's trust region, SLSQP's line search shrunk to nothing at the kink of a peak
      // constraint) goes on from that point with fresh steps while each go reduces the violation.
      std::vector<double> from = x0;
      for (int left = per_start; !run.stopped();) {
        const size_t before = run.history.size();
        const double violation = run.has_best ? run.best_violation : HUGE_VAL;
        term = stage == "ceres" ? detail::run_ceres(run, from, left)
                                : detail::run_nlopt(run, stage.substr(6), from, left);
        left -= static_cast<int>(run.history.size() - before);
        if (!is_local(stage) || run.best_feasible || left < 10 ||
            !(run.best_violation < 0.999 * violation))
          break;
        from = run.best_x;
      }
    }
    ends.push_back(prefix + stage + ": " + term);
  }
  return ends;
}

/// The start of restart `r` > 0: `start` moved by a seeded uniform step of up to kRestartSpread in
/// each searched coordinate (x space: on a log scale a factor of 0.61 to 1.65), in the box.
std::vector<double> restart_start(const DesignSpace& space, const control::Design<double>& start,
                                  std::uint64_t seed) {
  std::vector<double> x = space.to_x(start);
  const auto lo = space.lower(), hi = space.upper();
  const std::vector<double> u =
      eval::unit_points(eval::Sampling::kUniform, 1, static_cast<int>(x.size()), seed);
  for (size_t j = 0; j < x.size(); ++j)
    x[j] = std::clamp(x[j] + kRestartSpread * (2 * u[j] - 1), lo[j], hi[j]);
  return x;
}

/// Whether a run (its training feasibility, its held-out evaluation) beats another: feasible on
/// the training plants first, then on the held-out ones, then the lower held-out objective (or,
/// while infeasible there, the smaller violation).
bool better(bool train_a, const eval::Evaluation& a, bool train_b, const eval::Evaluation& b) {
  if (train_a != train_b) return train_a;
  const bool fa = a.feasible(detail::kFeasTol), fb = b.feasible(detail::kFeasTol);
  if (fa != fb) return fa;
  return fa ? a.objective < b.objective : detail::violation(a) < detail::violation(b);
}

}  // namespace

TuneResult tune(const TuneProblem& problem, const TuneOptions& options, const ProgressFn& progress,
                const std::atomic<bool>* stop, EvaluationLog* log) {
  options.validate(problem.space, problem.eval, problem.sim.source);
  const auto t0 = std::chrono::steady_clock::now();
  const sim::Problem& sp = problem.sim;
  const auto& unc = problem.eval.uncertainty;
  const std::vector<eval::PlantSample> plants = eval::training_plants(sp, unc);
  const std::vector<eval::PlantSample> held = eval::holdout_plants(sp, unc);
  const auto& con = problem.eval.constraints;
  const double unseen = con.peak_u_unseen > 0 ? con.peak_u_unseen : con.peak_u_relative;
  const bool calibrate = !held.empty() && con.peak_u_relative > 0;

  std::vector<std::vector<int>> groups;
  if (options.per_case)
    for (size_t c = 0; c < sp.cases.size(); ++c) groups.push_back({static_cast<int>(c)});
  else
    groups.push_back({});

  std::vector<control::Design<double>> own;
  for (const auto& c : sp.cases) own.push_back(c.design);
  std::vector<int> all_stages;
  for (size_t s = 0; s < options.stages.size(); ++s) all_stages.push_back(static_cast<int>(s));

  TuneResult result;
  result.stages = options.stages;
  int evals = 0;
  const int budget = static_cast<int>(groups.size()) * options.max_evals *
                     static_cast<int>(all_stages.size()) *
                     (options.restarts + (calibrate ? kCalibrationRounds : 0));
  for (const auto& group : groups) {
    eval::Evaluator ev(sp, problem.eval, plants, group, options.threads);
    ev.set_gradient_parameters(problem.space.free());
    ev.set_reference(own);
    std::optional<eval::Evaluator> hold;  // judged with the peak ratio allowed on unseen plants
    eval::EvalSpec hold_spec = problem.eval;
    hold_spec.constraints.peak_u_relative = unseen;
    if (!held.empty()) {
      hold.emplace(sp, hold_spec, held, group, options.threads);
      hold->set_reference(own);
    }
    DesignSpace space = problem.space;
    const int first = group.empty() ? 0 : group[0];
    space.start = space.project(space.start_given ? space.start : sp.cases[first].design);
    auto new_run = [&](std::uint64_t seed, const std::vector<double>& x, const std::string& label) {
      auto run =
          std::make_unique<detail::Run>(ev, space, options, progress, stop, &evals, budget, t0, log);
      run->condition21_margin = problem.eval.constraints.condition21_margin;
      run->seed = seed;
      run->stage_name = label;
      run->evaluate(x.data(), false);
      return run;
    };
    // Runs of the whole pipeline from the start, each seeded apart: `restarts` of them, then
    // (peak calibration) while the best run's held-out peak ratios exceed the allowance, at most
    // kCalibrationRounds more, with the training limits of each offending (case, mode,
    // coordinate) tightened by its excess (and 0.5 % more). The held-out plants pick the best.
    std::unique_ptr<detail::Run> best;
    Holdout ho;
    std::vector<HistoryPoint> history;
    const int n = sp.dof();
    std::vector<double> scale(calibrate ? ev.jobs() / static_cast<int>(plants.size()) * n : 0, 1.0);
    ho.peak_scale = scale;
    for (int r = 0; !(best && best->stopped()); ++r) {
      if (r >= options.restarts) {
        if (!calibrate || ho.calibration_rounds == kCalibrationRounds) break;
        const std::vector<double> ratio = hold->peak_ratios(ho.evaluation);
        std::vector<double> factor(ratio.size(), 1.0);
        for (size_t k = 0; k < ratio.size(); ++k)
          if (ratio[k] > unseen) factor[k] = unseen / ratio[k] * 0.995;
        if (std::all_of(factor.begin(), factor.end(), [](double f) { return f == 1.0; })) break;
        ev.scale_peak_limits(factor);
        for (size_t k = 0; k < factor.size(); ++k) scale[k] *= factor[k];
        ++ho.calibration_rounds;
      }
      const std::string prefix = hold ? "run " + std::to_string(r + 1) + ": " : "";
      const std::uint64_t seed = r == 0 ? options.seed : eval::stream_seed(options.seed, r);
      auto run = new_run(seed, r == 0 ? space.to_x(space.start) : restart_start(space, space.start, seed),
                         prefix + "start");
      const std::string& first_stage = options.stages.front();
      if (r == 0 && con.no_divergence && run->best_eval.diverged > 0 &&
          (first_stage == "ceres" || first_stage.rfind("nlopt:LD_", 0) == 0))
        throw ConfigError(sp.source,
                          "optimizer: " + first_stage + " follows the gradient, and a diverging " +
                              "rollout has none: the start diverges on " +
                              std::to_string(run->best_eval.diverged) +
                              " training rollout(s), so no_divergence cannot be met from there; " +
                              "run it after a derivative-free stage, e.g. stages: [nlopt:LN_SBPLX, " +
                              first_stage + "]");
      for (auto& t : run_stages(*run, options, all_stages, prefix)) result.terminations.push_back(t);
      if (run->log_failure) std::rethrow_exception(run->log_failure);
      run->complete_best();
      history.insert(history.end(), run->history.begin(), run->history.end());
      if (!hold) {
        best = std::move(run);
        continue;
      }
      const eval::Evaluation e = hold->evaluate(space.from_x(run->best_x.data()));
      ho.restart_objectives.push_back(e.objective);
      ho.restart_feasible.push_back(e.feasible(detail::kFeasTol));
      std::string broken;
      for (size_t k = 0; k < e.constraints.size(); ++k)
        if (e.constraints[k] > detail::kFeasTol)
          broken += (broken.empty() ? "" : ", ") + e.constraint_names[k] + " " +
                    std::to_string(e.constraints[k]);
      ho.restart_violations.push_back(broken);
      if (!best || better(run->best_feasible, e, best->best_feasible, ho.evaluation)) {
        ho.chosen = r;
        ho.evaluation = e;
        ho.peak_scale = scale;
        best = std::move(run);
      }
    }
    if (hold) ho.peak_ratio = hold->peak_ratios(ho.evaluation);
    result.case_names.push_back(group.empty() ? "" : sp.cases[first].name);
    result.designs.push_back(space.from_x(best->best_x.data()));
    result.objectives.push_back(best->best_value);
    result.evaluations.push_back(best->best_eval);
    result.training_peak_ratio.push_back(ev.peak_ratios(best->best_eval));
    result.history.push_back(history);
    if (hold) result.holdout.push_back(ho);
    result.interrupted = result.interrupted || best->stopped();
    result.rollouts += ev.rollouts() + (hold ? hold->rollouts() : 0);
  }
  result.evals = evals;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

std::vector<FrontPoint> tune_front(const TuneProblem& problem, const TuneOptions& options,
                                   std::vector<double> budgets, const ProgressFn& progress,
                                   const std::atomic<bool>* stop) {
  if (options.per_case)
    throw ConfigError(problem.sim.source, "--front tunes one design for all cases; drop --per-case");
  if (budgets.empty() || std::any_of(budgets.begin(), budgets.end(), [](double b) { return !(b > 0); }))
    throw ConfigError(problem.sim.source, "--front: expected peak budgets > 0, e.g. 1.0,1.05,1.1");
  std::sort(budgets.begin(), budgets.end());
  budgets.erase(std::unique(budgets.begin(), budgets.end()), budgets.end());
  const auto& con = problem.eval.constraints;
  const double excess = con.peak_u_unseen > 0 ? con.peak_u_unseen - con.peak_u_relative : 0;
  std::vector<std::string> local;  // the pipeline's local stages (its last stage if none is)
  for (const auto& s : options.stages)
    if (is_local(s)) local.push_back(s);
  if (local.empty()) local.push_back(options.stages.back());
  std::vector<FrontPoint> front;
  for (double b : budgets) {
    if (stop != nullptr && stop->load()) break;
    TuneProblem p = problem;
    p.eval.constraints.peak_u_relative = b;
    if (excess > 0) p.eval.constraints.peak_u_unseen = b + excess;
    TuneOptions o = options;
    if (!front.empty()) {
      p.space.start = front.back().result.designs.front();
      p.space.start_given = true;
      o.stages = local;
      o.restarts = 1;
    }
    front.push_back({b, tune(p, o, progress, stop)});
  }
  return front;
}

}  // namespace sltune::tune

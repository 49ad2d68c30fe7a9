// tune() and tune_front(): runs of the stage pipeline on a design's training plants, the peak
// calibration and the choice among the runs on held-out plants.
#include "sltune/tune/tuner.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include "backend.hpp"
#include "sltune/error.hpp"

namespace sltune::tune {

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

std::vector<AtBound> at_bounds(const DesignSpace& space, const TuneResult& result) {
  std::vector<AtBound> out;
  for (size_t i = 0; i < result.designs.size(); ++i)
    for (const int k : space.free()) {
      const ParamSpace& p = space.p[k];
      const double x = result.designs[i][k];
      auto coordinate = [&](double v) { return p.log ? std::log(v) : v; };
      const double width = coordinate(p.hi) - coordinate(p.lo);
      if (!(width > 0)) continue;
      const double from_lo = std::abs(coordinate(x) - coordinate(p.lo)) / width;
      const double from_hi = std::abs(coordinate(x) - coordinate(p.hi)) / width;
      if (std::min(from_lo, from_hi) <= kAtBoundTolerance)
        out.push_back(
            {i < result.case_names.size() ? result.case_names[i] : "", i, k, from_hi < from_lo, x});
    }
  return out;
}

namespace {

/// Start points of a local stage: the best point so far, then Sobol points of the box.
std::vector<std::vector<double>> starts(const DesignSpace& space, const std::vector<double>& x0,
                                        int count, std::uint64_t seed) {
  std::vector<std::vector<double>> out{x0};
  const auto lo = space.lower(), hi = space.upper();
  const std::vector<double> u =
      eval::unit_points(eval::Sampling::kSobol, count - 1, static_cast<int>(lo.size()), seed);
  for (int i = 0; i + 1 < count; ++i) {
    std::vector<double> x(lo.size());
    for (size_t j = 0; j < lo.size(); ++j) x[j] = lo[j] + (hi[j] - lo[j]) * u[i * lo.size() + j];
    out.push_back(x);
  }
  return out;
}

/// Runs `stages` on `search` in order, each from the best point so far; returns how each ended.
/// Stage s is the options' stage `first + s` (in the history and the journal).
std::vector<std::string> run_stages(detail::Search& search, const std::vector<Stage>& stages,
                                    const std::string& prefix, int first = 0) {
  const TuneOptions& options = search.options;
  std::vector<std::string> ends;
  for (size_t s = 0; s < stages.size() && !search.stopped(); ++s) {
    const Stage& stage = stages[s];
    search.stage = first + static_cast<int>(s);
    search.stage_name = prefix + stage.text;
    const int n_starts = stage.local() ? options.multistart : 1;
    const int per_start = std::max(1, options.max_evals / n_starts);
    std::string term;
    for (const auto& x0 : starts(search.space, search.best_x, n_starts, search.seed + s)) {
      // A local search that stops short of its budget with the best point still infeasible
      // (COBYLA's trust region, SLSQP's line search shrunk to nothing at the kink of a peak
      // constraint) goes on from that point with fresh steps while each go reduces the violation.
      std::vector<double> from = x0;
      for (int left = per_start; !search.stopped();) {
        const size_t before = search.history.size();
        const double violation = search.has_best ? search.best_violation : HUGE_VAL;
        search.begin_stage(stage.local());
        term = detail::backend(stage).run(search, stage, from, left);
        left -= static_cast<int>(search.history.size() - before);
        if (!stage.local() || search.best_feasible || left < 10 ||
            !(search.best_violation < 0.999 * violation))
          break;
        from = search.best_x;
      }
    }
    ends.push_back(search.stage_name + ": " + term);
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

/// The polish of a converged design: the index of the last local stage of `stages` (of the last
/// stage if none is local). From a converged design one constraint-handling local method is
/// what a step needs; the global or simplex stages before it spend their evaluations away from
/// that start
/// (measured on ppr_robust's front, from the design at 1.1, COBYLA alone against SBPLX then
/// COBYLA: 1.05 0.935 after 614 evaluations against 0.937 after 3,383; 1.2 0.805 after 198
/// against 0.805 after 632; 1.0 infeasible after 833 against 3,325).
int polish_stage(const std::vector<std::string>& stages) {
  int polish = static_cast<int>(stages.size()) - 1;
  for (int k = 0; k < static_cast<int>(stages.size()); ++k)
    if (const auto stage = Stage::parse(stages[k]); stage && stage->local()) polish = k;
  return polish;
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

/// The constraints `e` breaks, each with its value ("condition21 0.012, ..."); "" when none.
std::string broken_constraints(const eval::Evaluation& e) {
  std::string broken;
  for (size_t k = 0; k < e.constraints.size(); ++k)
    if (e.constraints[k] > detail::kFeasTol)
      broken += (broken.empty() ? "" : ", ") + e.constraint_names[k] + " " +
                std::to_string(e.constraints[k]);
  return broken;
}

/// What the designs of one tune() share.
struct Context {
  Context(const TuneProblem& problem, const TuneOptions& options, const ProgressFn& progress,
          const std::atomic<bool>* stop, EvaluationLog* log);

  const TuneProblem& problem;
  const TuneOptions& options;
  const ProgressFn& progress;
  const std::atomic<bool>* stop;
  EvaluationLog* log;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::vector<Stage> stages;
  std::vector<eval::PlantSample> training, held_out;
  std::vector<control::Design<double>> problem_gains;  ///< per case, the reference
  std::vector<std::vector<int>> groups;                ///< the cases of each design (empty: all)
  double unseen_peak = 0;  ///< the relative peak |u| allowed on plants the optimiser never sees
  bool calibrate = false;  ///< tighten the training peak limits until the held-out plants keep it
  int budget = 0;          ///< evaluations of the whole tune, for progress reports
  int evals = 0;           ///< evaluations so far
};

Context::Context(const TuneProblem& p, const TuneOptions& o, const ProgressFn& progress_fn,
                 const std::atomic<bool>* stop_flag, EvaluationLog* evaluation_log)
    : problem(p), options(o), progress(progress_fn), stop(stop_flag), log(evaluation_log) {
  for (const auto& s : o.stages) stages.push_back(*Stage::parse(s));
  training = eval::training_plants(p.sim, p.eval.uncertainty);
  held_out = eval::holdout_plants(p.sim, p.eval.uncertainty);
  for (const auto& c : p.sim.cases) problem_gains.push_back(c.design);
  if (o.per_case)
    for (size_t c = 0; c < p.sim.cases.size(); ++c) groups.push_back({static_cast<int>(c)});
  else
    groups.push_back({});
  const auto& con = p.eval.constraints;
  unseen_peak = con.unseen_peak();
  calibrate = !held_out.empty() && con.peak_u_relative > 0;
  budget = static_cast<int>(groups.size()) * o.max_evals *
           (static_cast<int>(stages.size()) * (o.restarts + (calibrate ? kCalibrationRounds : 0)) +
            p.eval.uncertainty.adversarial_rounds);
}

/// The tune of one design for the cases of `group`: runs of the whole pipeline from the start,
/// each seeded apart: `restarts` of them, then (peak calibration) while the best run's held-out
/// peak ratios exceed the allowance, at most kCalibrationRounds more, with the training limits of
/// each offending (case, mode, coordinate) tightened by its excess (and 0.5 % more). The held-out
/// plants pick the best.
class DesignTuner {
 public:
  DesignTuner(Context& c, const std::vector<int>& group);
  /// Runs the pipeline as many times as the restarts and the calibration ask.
  void run_restarts();
  /// The chosen design, its evaluations and how the stages ended.
  void add_to(TuneResult& result) const;

 private:
  /// Restart `r` of the pipeline: from the start point (the first) or near it.
  std::unique_ptr<detail::Search> run_pipeline(int r);
  /// The calibration step: false when no held-out peak ratio exceeds its allowance (or the
  /// rounds are used up).
  bool tighten_peak_limits();
  /// Keeps `search` (restart `r`) when the held-out plants prefer it to the best so far.
  void choose(std::unique_ptr<detail::Search> search, int r);
  /// Adversarial round `round`: the worst-case search's plants added to the training set (a new
  /// evaluator); false when it finds none worse than the training set's.
  bool add_worst_plants(int round);
  /// The pipeline's polish from the best design so far, on the current training set.
  std::unique_ptr<detail::Search> run_polish(int round);
  /// An evaluator of `plants` with the reference and the peak calibration so far.
  std::unique_ptr<eval::Evaluator> make_training(std::vector<eval::PlantSample> plants) const;
  int first_case() const { return group_.empty() ? 0 : group_[0]; }

  Context& c_;
  const std::vector<int>& group_;
  std::vector<eval::PlantSample> plants_;  ///< the training set (grown by adversarial rounds)
  std::unique_ptr<eval::Evaluator> training_;
  std::vector<std::unique_ptr<eval::Evaluator>> retired_;  ///< earlier sets' (searches refer)
  std::vector<AdversarialRound> rounds_;
  /// The held-out plants, judged with the peak ratio allowed on unseen plants.
  std::optional<eval::Evaluator> held_out_;
  DesignSpace space_;
  std::vector<double> peak_scale_;  ///< per (case, mode, coordinate): training limits' factor
  Holdout holdout_;
  std::unique_ptr<detail::Search> best_;
  std::vector<HistoryPoint> history_;
  std::vector<std::string> terminations_;
};

DesignTuner::DesignTuner(Context& c, const std::vector<int>& group)
    : c_(c), group_(group), plants_(c.training), space_(c.problem.space) {
  training_ = make_training(plants_);
  if (!c.held_out.empty()) {
    eval::EvalSpec spec = c.problem.eval;
    spec.constraints.peak_u_relative = c.unseen_peak;
    held_out_.emplace(c.problem.sim, spec, c.held_out, group, c.options.threads);
    held_out_->set_reference(c.problem_gains);
  }
  space_.start =
      space_.project(space_.start_given ? space_.start : c.problem.sim.cases[first_case()].design);
  const int n = c.problem.sim.dof();
  peak_scale_.assign(c.calibrate ? training_->jobs() / static_cast<int>(c.training.size()) * n : 0,
                     1.0);
  holdout_.peak_scale = peak_scale_;
}

void DesignTuner::run_restarts() {
  for (int r = 0; !(best_ && best_->stopped()); ++r) {
    if (r >= c_.options.restarts && !tighten_peak_limits()) break;
    std::unique_ptr<detail::Search> search = run_pipeline(r);
    history_.insert(history_.end(), search->history.begin(), search->history.end());
    if (held_out_)
      choose(std::move(search), r);
    else
      best_ = std::move(search);
  }
  for (int round = 0; round < c_.problem.eval.uncertainty.adversarial_rounds; ++round) {
    if (best_->stopped() || !add_worst_plants(round)) break;
    std::unique_ptr<detail::Search> search = run_polish(round);
    history_.insert(history_.end(), search->history.begin(), search->history.end());
    if (held_out_) holdout_.evaluation = held_out_->evaluate(space_.from_x(search->best_x.data()));
    best_ = std::move(search);  // the continuation: it knows the plants the last one failed on
  }
  if (held_out_) holdout_.peak_ratio = held_out_->peak_ratios(holdout_.evaluation);
}

std::unique_ptr<eval::Evaluator> DesignTuner::make_training(
    std::vector<eval::PlantSample> plants) const {
  auto e = std::make_unique<eval::Evaluator>(c_.problem.sim, c_.problem.eval, std::move(plants),
                                             group_, c_.options.threads);
  e->set_gradient_parameters(c_.problem.space.free());
  e->set_reference(c_.problem_gains);
  if (std::any_of(peak_scale_.begin(), peak_scale_.end(), [](double f) { return f != 1.0; }))
    e->scale_peak_limits(peak_scale_);
  return e;
}

bool DesignTuner::add_worst_plants(int round) {
  const control::Design<double> d = space_.from_x(best_->best_x.data());
  const eval::LabelledGains set{"tuned", std::vector(c_.problem.sim.cases.size(), d)};
  eval::VerifyOptions vo;
  vo.seed = eval::stream_seed(c_.options.seed, 7000 + round);
  vo.threads = c_.options.threads;
  vo.search_points = c_.problem.eval.uncertainty.adversarial_points;
  vo.polish_iterations = c_.problem.eval.uncertainty.adversarial_iterations;
  AdversarialRound r;
  r.added = eval::worst_plants(c_.problem.sim, c_.problem.eval, set, plants_,
                               c_.problem.eval.uncertainty.adversarial_plants, vo);
  rounds_.push_back(r);
  if (r.added.empty()) return false;
  for (const eval::WorstPlant& w : r.added) plants_.push_back(w.plant);
  retired_.push_back(std::move(training_));
  training_ = make_training(plants_);
  return true;
}

std::unique_ptr<detail::Search> DesignTuner::run_polish(int round) {
  const int k = polish_stage(c_.options.stages);
  const std::string prefix = "adversarial " + std::to_string(round + 1) + ": ";
  auto search = std::make_unique<detail::Search>(*training_, space_, c_.options, c_.progress,
                                                 c_.stop, &c_.evals, c_.budget, c_.t0, c_.log);
  search->condition21_margin = c_.problem.eval.constraints.condition21_margin;
  search->seed = eval::stream_seed(c_.options.seed, 9000 + round);
  search->stage = k;
  search->stage_name = prefix + "start";
  search->evaluate(best_->best_x.data(), false);
  for (auto& t : run_stages(*search, {c_.stages[k]}, prefix, k)) terminations_.push_back(t);
  if (search->log_failure) std::rethrow_exception(search->log_failure);
  search->complete_best();
  return search;
}

std::unique_ptr<detail::Search> DesignTuner::run_pipeline(int r) {
  const TuneOptions& o = c_.options;
  const std::string prefix = held_out_ ? "run " + std::to_string(r + 1) + ": " : "";
  const std::uint64_t seed = r == 0 ? o.seed : eval::stream_seed(o.seed, r);
  const std::vector<double> x0 =
      r == 0 ? space_.to_x(space_.start) : restart_start(space_, space_.start, seed);
  auto search = std::make_unique<detail::Search>(*training_, space_, o, c_.progress, c_.stop,
                                                 &c_.evals, c_.budget, c_.t0, c_.log);
  search->condition21_margin = c_.problem.eval.constraints.condition21_margin;
  search->seed = seed;
  search->stage_name = prefix + "start";
  search->evaluate(x0.data(), false);
  if (r == 0) {
    const std::string why =
        diverging_start_error(o.stages, c_.problem.eval, search->best_eval.diverged);
    if (!why.empty()) throw ConfigError(c_.problem.sim.source, "optimizer: " + why);
  }
  for (auto& t : run_stages(*search, c_.stages, prefix)) terminations_.push_back(t);
  if (search->log_failure) std::rethrow_exception(search->log_failure);
  search->complete_best();
  return search;
}

bool DesignTuner::tighten_peak_limits() {
  if (!c_.calibrate || holdout_.calibration_rounds == kCalibrationRounds) return false;
  const std::vector<double> ratio = held_out_->peak_ratios(holdout_.evaluation);
  std::vector<double> factor(ratio.size(), 1.0);
  for (size_t k = 0; k < ratio.size(); ++k)
    if (ratio[k] > c_.unseen_peak) factor[k] = c_.unseen_peak / ratio[k] * 0.995;
  if (std::all_of(factor.begin(), factor.end(), [](double f) { return f == 1.0; })) return false;
  training_->scale_peak_limits(factor);
  for (size_t k = 0; k < factor.size(); ++k) peak_scale_[k] *= factor[k];
  ++holdout_.calibration_rounds;
  return true;
}

void DesignTuner::choose(std::unique_ptr<detail::Search> search, int r) {
  const eval::Evaluation e = held_out_->evaluate(space_.from_x(search->best_x.data()));
  holdout_.restart_objectives.push_back(e.objective);
  holdout_.restart_feasible.push_back(e.feasible(detail::kFeasTol));
  holdout_.restart_violations.push_back(broken_constraints(e));
  if (!best_ || better(search->best_feasible, e, best_->best_feasible, holdout_.evaluation)) {
    holdout_.chosen = r;
    holdout_.evaluation = e;
    holdout_.peak_scale = peak_scale_;
    best_ = std::move(search);
  }
}

void DesignTuner::add_to(TuneResult& result) const {
  result.terminations.insert(result.terminations.end(), terminations_.begin(), terminations_.end());
  result.case_names.push_back(group_.empty() ? "" : c_.problem.sim.cases[first_case()].name);
  result.designs.push_back(space_.design_at(best_->best_x.data()));
  result.objectives.push_back(best_->best_value);
  result.evaluations.push_back(best_->best_eval);
  result.training_peak_ratio.push_back(training_->peak_ratios(best_->best_eval));
  result.substeps.resize(2 * c_.problem.sim.cases.size(), 0);
  for (const int c : training_->cases())
    for (const sim::Mode m : {sim::Mode::kContinuous, sim::Mode::kSampled})
      result.substeps[2 * c + (m == sim::Mode::kSampled)] = training_->substeps(c, m);
  result.history.push_back(history_);
  if (held_out_) result.holdout.push_back(holdout_);
  result.interrupted = result.interrupted || best_->stopped();
  result.rollouts += training_->rollouts() + (held_out_ ? held_out_->rollouts() : 0);
  for (const auto& e : retired_) result.rollouts += e->rollouts();
  result.adversarial.push_back(rounds_);
}

}  // namespace

TuneResult tune(const TuneProblem& problem, const TuneOptions& options, const ProgressFn& progress,
                const std::atomic<bool>* stop, EvaluationLog* log) {
  options.validate(problem.space, problem.eval, problem.sim.source);
  Context c(problem, options, progress, stop, log);
  TuneResult result;
  result.stages = options.stages;
  for (const auto& group : c.groups) {
    DesignTuner design(c, group);
    design.run_restarts();
    design.add_to(result);
  }
  result.evals = c.evals;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.t0).count();
  return result;
}

std::string_view to_string(FrontOf of) { return of == FrontOf::peak ? "peak" : "settled"; }

std::optional<FrontOf> front_of(std::string_view name) {
  if (name == "peak") return FrontOf::peak;
  if (name == "settled") return FrontOf::settled;
  return std::nullopt;
}

TuneProblem at_budget(const TuneProblem& problem, FrontOf of, double budget) {
  TuneProblem p = problem;
  if (!(budget > 0)) return p;
  auto& con = p.eval.constraints;
  if (of == FrontOf::settled) {
    // An allowance of the verdict's own (no training one) stays, never below the budget.
    if (con.settled_rms_relative > 0 && con.settled_rms_unseen > 0)
      con.settled_rms_unseen = budget + (con.settled_rms_unseen - con.settled_rms_relative);
    else if (con.settled_rms_unseen > 0)
      con.settled_rms_unseen = std::max(con.settled_rms_unseen, budget);
    con.settled_rms_relative = budget;
  } else {
    if (con.peak_u_unseen > 0)
      con.peak_u_unseen = budget + (con.peak_u_unseen - con.peak_u_relative);
    con.peak_u_relative = budget;
  }
  return p;
}

double own_budget(const TuneProblem& problem, FrontOf of) {
  const auto& con = problem.eval.constraints;
  return of == FrontOf::settled ? con.settled_rms_relative : con.peak_u_relative;
}

std::vector<FrontPoint> tune_front(const TuneProblem& problem, const TuneOptions& options,
                                   std::vector<double> budgets, FrontOf of,
                                   const ProgressFn& progress, const std::atomic<bool>* stop,
                                   EvaluationLog* anchor_log) {
  if (options.per_case)
    throw ConfigError(problem.sim.source,
                      "--front tunes one design for all cases; drop --per-case");
  if (budgets.empty() ||
      std::any_of(budgets.begin(), budgets.end(), [](double b) { return !(b > 0); }))
    throw ConfigError(problem.sim.source, "--front: expected budgets > 0, e.g. 1.0,1.05,1.1");
  std::sort(budgets.begin(), budgets.end());
  budgets.erase(std::unique(budgets.begin(), budgets.end()), budgets.end());
  const double own = own_budget(problem, of);
  const std::string polish = options.stages[polish_stage(options.stages)];
  // The anchor: the budget nearest the problem's own (none set: the loosest), by the whole
  // pipeline (at the problem's own budget that is the problem's default tune, which anchor_log
  // may replay); then outward, each budget from its inner neighbour's design with the polish,
  // one run.
  size_t anchor = budgets.size() - 1;
  if (own > 0) {
    anchor = 0;
    for (size_t i = 1; i < budgets.size(); ++i)
      if (std::abs(budgets[i] - own) < std::abs(budgets[anchor] - own)) anchor = i;
  }
  std::vector<FrontPoint> front(budgets.size());
  std::vector<char> done(budgets.size(), 0);
  auto run = [&](size_t i, size_t from) {
    if (stop != nullptr && stop->load()) return;
    TuneProblem p = at_budget(problem, of, budgets[i]);
    TuneOptions o = options;
    EvaluationLog* log = budgets[i] == own ? anchor_log : nullptr;
    if (from != i) {
      if (!done[from]) return;
      p.space.start = front[from].result.designs.front();
      p.space.start_given = true;
      o.stages = {polish};
      o.restarts = 1;
      log = nullptr;
    }
    front[i] = {budgets[i], tune(p, o, progress, stop, log)};
    done[i] = 1;
  };
  run(anchor, anchor);
  for (size_t i = anchor + 1; i < budgets.size(); ++i) run(i, i - 1);
  for (size_t i = anchor; i-- > 0;) run(i, i + 1);
  std::vector<FrontPoint> out;
  for (size_t i = 0; i < budgets.size(); ++i)
    if (done[i]) out.push_back(std::move(front[i]));
  return out;
}

}  // namespace sltune::tune

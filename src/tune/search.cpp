// Search: one run of the pipeline from one start point, the state the back-ends share.
#include "search.hpp"

#include <algorithm>
#include <cmath>

namespace sltune::tune::detail {

Search::Search(const eval::Evaluator& e, const DesignSpace& s, const TuneOptions& o,
               const ProgressFn& progress, const std::atomic<bool>* stop, int* evals_total,
               int budget, std::chrono::steady_clock::time_point t0, EvaluationLog* log)
    : evaluator(e),
      space(s),
      options(o),
      progress_(progress),
      stop_(stop),
      evals_total_(evals_total),
      budget_(budget),
      t0_(t0),
      log_(log) {}

double violation(const eval::Evaluation& e) {
  double v = 0;
  for (double g : e.constraints) v = std::max(v, g);
  return v;
}

const eval::Evaluation& Search::evaluate(const double* x, bool gradient) {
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
  if (replayed != nullptr && log_->unconfirmed(*evals_total_ + 1)) {
    try {
      log_->confirm(*evals_total_ + 1, evaluator.evaluate(space.from_x(x), gradient, false));
    } catch (...) {  // written by a build whose results differ
      log_failure = std::current_exception();
    }
  }
  if (replayed != nullptr) {
    cached_ = *replayed;
  } else {
    cached_ = evaluator.evaluate(space.from_x(x), gradient, false);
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
  if (stall_rule_) stage_best_.push_back(best_feasible ? best_value : HUGE_VAL);
  if (progress_) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    progress_(
        {stage_name, *evals_total_, budget_, best_value, best_feasible, best_violation, elapsed});
  }
  return cached_;
}

void Search::begin_stage(bool local) {
  stall_rule_ = local && options.stall_evals > 0;
  stage_best_.clear();
}

bool Search::stalled() const {
  const size_t w = static_cast<size_t>(options.stall_evals);
  if (!stall_rule_ || stage_best_.size() <= w) return false;
  const double before = stage_best_[stage_best_.size() - 1 - w], now = stage_best_.back();
  return std::isfinite(before) && now >= before - options.stall_rel * std::abs(before);
}

void Search::complete_best() {
  if (!best_eval.jobs.empty()) return;
  best_eval = evaluator.evaluate(space.from_x(best_x.data()), best_gradient_);
}

void Search::to_x_gradient(const std::vector<double>& dg, const double* x, double* out) const {
  const control::Design<double> d = space.from_x(x);
  const std::vector<int> f = space.free();
  for (size_t j = 0; j < f.size(); ++j) out[j] = dg[f[j]] * space.dvalue_dx(static_cast<int>(j), d);
}

}  // namespace sltune::tune::detail

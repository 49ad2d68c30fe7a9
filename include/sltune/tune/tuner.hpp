// tune(): chooses the SL design parameters that minimise the aggregated tracking cost over a
// mismatch set, subject to condition (21) and the problem's constraints, with NLopt or Ceres.
#pragma once

#include <atomic>
#include <concepts>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "sltune/eval/evaluator.hpp"
#include "sltune/eval/verify.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/tune/design_space.hpp"
#include "sltune/tune/stage.hpp"

namespace sltune::tune {

/// A constraint g(x) <= kFeasibilityTolerance counts as met.
inline constexpr double kFeasibilityTolerance = 1e-6;

/// How to optimise. A run is a pipeline of stages ("nlopt:GN_ISRES", "nlopt:LN_COBYLA",
/// "ceres"), each starting from the best point so far. With held-out plants
/// (uncertainty.holdout) the pipeline runs `restarts` times with different seeds; then, with
/// relative peak limits, while the best run's held-out peak ratio on some (case, mode,
/// coordinate) exceeds the ratio allowed on unseen plants (constraints.peak_u_unseen, default
/// the budget peak_u_relative), that
/// coordinate's training limits are tightened by the excess and the pipeline runs again (at
/// most kCalibrationRounds more times), so that the budget holds on plants the optimiser never
/// saw. The run that does best on the held-out plants is kept.
struct TuneOptions {
  std::vector<std::string> stages{"nlopt:LN_COBYLA"};
  int max_evals = 300;    ///< per stage (Ceres: iterations)
  double time_limit = 0;  ///< s per stage, 0 = none
  double xtol_rel = 1e-4;
  double ftol_rel = 1e-6;
  /// The stall rule: a local NLopt stage ends when its best feasible objective has not fallen
  /// by more than stall_rel (relative) over its last stall_evals evaluations (0: no rule). The
  /// default, measured on every shipped problem (docs/results.md): 29-68 % fewer evaluations,
  /// objectives within +3.9 % / -17 % and no verdict lost.
  int stall_evals = 60;
  double stall_rel = 1e-3;
  int multistart = 1;  ///< local stages: start point + (n - 1) Sobol points
  std::uint64_t seed = 1;
  int threads = 0;        ///< rollouts in parallel; <= 0: OpenMP default
  bool per_case = false;  ///< one design per case instead of one for all
  int restarts = 1;       ///< seeded runs of the whole pipeline (> 1 needs held-out plants)

  /// What is wrong with option `field` ("stages", "max_evals", "multistart", "restarts",
  /// "time_limit" or "stall_evals") taken on its own, or "" when nothing is.
  std::string field_error(const std::string& field) const;
  /// Why `restarts` cannot be used with `spec` (no held-out plants to choose by), or "".
  std::string restarts_error(const eval::EvalSpec& spec) const;
  /// Throws ConfigError naming the field when an option is unusable with this problem.
  void validate(const DesignSpace& space, const eval::EvalSpec& spec,
                const std::string& where = "options") const;
};

/// Every tune option once: f(name, member, changes_result) for each, in the order the journal's
/// fingerprint names them. The fingerprint (the options that change the result: a journal of
/// other ones is refused by --resume), report.json's "optimizer", Python's TuneProblem.options
/// and the keys the problem file's optimizer section accepts all follow this list, so a new
/// option is one entry here plus its reader rule (read_options, src/io/tune_file.cpp) and, where
/// the CLI and Python override it, their argument. `O` is TuneOptions or const TuneOptions.
template <class O, class F>
requires std::same_as<std::remove_const_t<O>, TuneOptions>
void option_fields(O& o, F&& f) {
  f("stages", o.stages, true);
  f("max_evals", o.max_evals, true);
  f("multistart", o.multistart, true);
  f("restarts", o.restarts, true);
  f("seed", o.seed, true);
  f("xtol_rel", o.xtol_rel, true);
  f("ftol_rel", o.ftol_rel, true);
  f("time_limit", o.time_limit, true);
  f("stall_evals", o.stall_evals, true);
  f("stall_rel", o.stall_rel, true);
  f("per_case", o.per_case, true);
  f("threads", o.threads, false);  // the same bits at any thread count
}
/// The names of option_fields, in its order.
std::vector<std::string> option_names();

/// Everything a tuning run needs, as loaded from a problem file.
struct TuneProblem {
  sim::Problem sim;
  eval::EvalSpec eval;
  DesignSpace space;
  TuneOptions options;
  std::string description{};  ///< the problem file's free text
};

struct Progress {
  std::string stage;
  int evals = 0;      ///< evaluations so far in the run
  int max_evals = 0;  ///< budget of the whole run
  double best = 0;    ///< objective of the best point so far: the best feasible one, or
                      ///< while none is feasible the least infeasible one
  bool feasible = false;
  double violation = 0;  ///< largest constraint value at that point
  double elapsed = 0;    ///< s
};

struct HistoryPoint {
  int eval = 0;
  int stage = 0;
  double value = 0;
  double violation = 0;  ///< largest constraint value (<= 0 when feasible)
  double best = 0;
  bool feasible = false;
};

inline constexpr int kCalibrationRounds = 3;
/// A restart after the first starts up to this far from the start point in each searched
/// coordinate (x space: log scale for positive parameters).
inline constexpr double kRestartSpread = 0.5;

/// What the held-out plants said about one design.
struct Holdout {
  std::vector<double> restart_objectives;       ///< held-out objective of each run's result
  std::vector<bool> restart_feasible;           ///< ... and whether it met every constraint there
  std::vector<std::string> restart_violations;  ///< ... the constraints it broke there, if any
  int chosen = 0;                               ///< the run kept
  int calibration_rounds = 0;                   ///< runs with tightened peak limits
  /// Per (case, mode, coordinate), case-major, at the final design: the factor the training
  /// peak limits were multiplied by (1 = untouched), and the peak ratio on the held-out plants.
  std::vector<double> peak_scale, peak_ratio;
  eval::Evaluation evaluation;  ///< at the final design
};

/// One round of adversarial training: the plants the worst-case search added (none: the worst
/// case it found was within the training set's, and the rounds stopped).
struct AdversarialRound {
  std::vector<eval::WorstPlant> added;
};

struct TuneResult {
  std::vector<std::string> case_names;  ///< one per design when per_case
  /// One, or one per case; in the design box (a value past a bound by the rounding of the
  /// optimiser's log coordinates is put on it).
  std::vector<control::Design<double>> designs;
  std::vector<double> objectives;             ///< best objective per design
  std::vector<eval::Evaluation> evaluations;  ///< training evaluation at the best points
  std::vector<std::string> stages;
  std::vector<std::vector<HistoryPoint>> history;  ///< per design
  std::vector<std::string> terminations;           ///< per stage and design
  std::vector<Holdout> holdout;                    ///< per design, when there are held-out plants
  std::vector<std::vector<AdversarialRound>> adversarial;  ///< per design, its rounds
  /// Per design and (case, mode, coordinate), case-major: the training peak ratio (as
  /// Evaluator::peak_ratios) at the final design.
  std::vector<std::vector<double>> training_peak_ratio;
  /// Per problem case and mode (case-major, continuous then sampled): the RK4 steps per sample
  /// of the training set (Evaluator::substeps); 0 for a case not tuned.
  std::vector<int> substeps;
  int evals = 0;
  long rollouts = 0;  ///< every rollout run, values and gradients
  double seconds = 0;
  bool interrupted = false;

  bool feasible() const;
  /// One line: objective, evaluations, time, feasibility.
  std::string brief() const;
};

/// How near a bound of its box a tuned parameter counts as on it: as a fraction of the box on
/// the parameter's scale (log: |ln x - ln bound| / (ln max - ln min); linear: |x - bound| /
/// (max - min)).
inline constexpr double kAtBoundTolerance = 1e-3;

/// A free parameter of a tuned design that ended on a bound of the design box: the box, not the
/// plants, set its value (widen design.NAME.max or .min to let the optimiser go on).
struct AtBound {
  std::string case_name;  ///< the design's case when tuned per case, else ""
  size_t design = 0;      ///< into TuneResult::designs
  int index = 0;          ///< into control::Design
  bool upper = false;     ///< on max (else on min)
  double value = 0;
  std::string_view name() const { return control::Design<double>::kNames[index]; }
};
/// The free parameters of `result`'s designs within kAtBoundTolerance of a bound of `space`, per
/// design in order, by parameter (a box of zero width is left out: there is nothing to widen it
/// towards).
std::vector<AtBound> at_bounds(const DesignSpace& space, const TuneResult& result);

/// Why `stage` ("ceres", "nlopt:NAME") cannot run, or "" when it can (as Stage::parse says).
std::string stage_error(const std::string& stage);
/// Why `stage` cannot optimise `spec`, or "": stage_error, then its back-end's rule (Ceres keeps
/// to sums of squares without constraints along the run).
std::string stage_error(const std::string& stage, const eval::EvalSpec& spec);
/// Why the pipeline `stages` cannot keep the peak limits of `spec`, or "": MMA and CCSAQ stall on
/// a peak |u| (not smooth), and a global stage must not be the last (it ends off the limits).
std::string pipeline_error(const std::vector<std::string>& stages, const eval::EvalSpec& spec);
/// Why the pipeline `stages` cannot keep no_divergence of `spec` from a start that diverges on
/// `diverged` training rollouts, or "": a first stage that follows the gradient has none to
/// follow there. tune() checks it at the start's evaluation.
std::string diverging_start_error(const std::vector<std::string>& stages,
                                  const eval::EvalSpec& spec, int diverged);
/// Why the (case, mode) costs of `objective` cannot be combined as asked, or "": `dominance`
/// scores against the problem's own gains, so it needs normalise: problem_gains.
std::string combine_error(const eval::Objective& objective);
/// Why no design in `space` can keep a condition (21) margin above `required`, or "".
std::string condition21_error(const DesignSpace& space, double required);

using ProgressFn = std::function<void(const Progress&)>;

/// Where a tune records its evaluations and, when resumed, reads them back (io::Journal is the
/// file). The optimisers are deterministic for a fixed seed, so evaluation `index` (1-based, in
/// the order the tune asks for them) of a resumed run is at the recorded point and its recorded
/// values stand in for the rollouts.
class EvaluationLog {
 public:
  virtual ~EvaluationLog() = default;
  /// The evaluation recorded at `index`, or nullptr when the record ends before it. Throws
  /// ConfigError when the record is at another point (or without the gradient asked for).
  virtual const eval::Evaluation* replay(int index, const std::vector<double>& x,
                                         bool gradient) = 0;
  virtual void record(int index, int stage, const std::vector<double>& x, bool gradient,
                      const eval::Evaluation& e) = 0;
  /// Whether the replayed record at `index` must first be recomputed and confirmed: a record
  /// written by another build is trusted once this build reproduces it.
  virtual bool unconfirmed(int /*index*/) const { return false; }
  /// Throws ConfigError unless `fresh`, this build's evaluation at `index`, has the record's
  /// bits.
  virtual void confirm(int /*index*/, const eval::Evaluation& /*fresh*/) {}
};

/// Runs the optimisation. `stop` (e.g. set by SIGINT) ends it early with the best point so far.
/// With `log`, every evaluation is recorded there, and those it already holds are replayed.
TuneResult tune(const TuneProblem& problem, const TuneOptions& options,
                const ProgressFn& progress = {}, const std::atomic<bool>* stop = nullptr,
                EvaluationLog* log = nullptr);

/// What a front sweeps: the relative peak budget (constraints.peak_u_relative; peak_u_unseen
/// keeps its excess over it), the trade-off between tracking and actuator force, or the
/// settled-RMS allowance (constraints.settled_rms_relative; settled_rms_unseen keeps its excess,
/// or, set alone as the verdict's own allowance, stays unless the budget is looser), between
/// tracking and settled error. The tune and its verdict both take the shifted values.
enum class FrontOf { peak, settled };
std::string_view to_string(FrontOf of);
/// The kind named `name` ("peak" or "settled"), or none.
std::optional<FrontOf> front_of(std::string_view name);
/// `problem` with the swept constraint at `budget` (`problem` itself for a budget <= 0, a single
/// tune's).
TuneProblem at_budget(const TuneProblem& problem, FrontOf of, double budget);
/// The problem's own value of the swept constraint (settled: 0 when it sets none).
double own_budget(const TuneProblem& problem, FrontOf of);

/// The front: one tune per budget of `of`, returned in ascending order. The budget nearest the
/// problem's own (the largest when it sets none) runs the whole pipeline (at the problem's own
/// budget it is the problem's default tune, replayed from `anchor_log` when given: another run's
/// journal of it); each other starts from its neighbour towards that one with the pipeline's last
/// local stage (its last stage if none is local), one run. One design for all cases (not
/// per_case).
struct FrontPoint {
  double budget = 0;
  TuneResult result;
};
std::vector<FrontPoint> tune_front(const TuneProblem& problem, const TuneOptions& options,
                                   std::vector<double> budgets, FrontOf of = FrontOf::peak,
                                   const ProgressFn& progress = {},
                                   const std::atomic<bool>* stop = nullptr,
                                   EvaluationLog* anchor_log = nullptr);

}  // namespace sltune::tune

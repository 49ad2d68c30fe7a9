// Side-by-side comparison of gain sets on a set of true plants: per case and mode, ISE (mean and
// worst over the plants where every compared set converges), settled RMS and max error, peak
// |u|, the response to disturbance pulses, the minimum condition (21) margin and divergences.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sltune/control/loop_poles.hpp"
#include "sltune/control/sl_controller.hpp"
#include "sltune/eval/evaluator.hpp"

namespace sltune::eval {

/// A gain set: a label and one design per problem case.
struct LabelledGains {
  std::string label;
  std::vector<control::Design<double>> per_case;
};

/// Metrics of one gain set on one (case, mode) over the plants.
struct CompareCell {
  int diverged = 0;
  double ise_mean = 0, ise_worst = 0;  ///< weighted ISE over the common plants
  std::vector<double> rms_settled;     ///< per coordinate, mean over the common plants
  std::vector<double> max_settled;     ///< per coordinate, worst over the common plants
  std::vector<double> peak_u;          ///< per coordinate, worst over the common plants
  bool has_pulse = false;
  double pulse_peak_mean = 0, pulse_peak_worst = 0;  ///< max |e| on the pulsed coordinate
  double recovery_mean = 0, recovery_worst = 0;      ///< s from pulse start until |e| stays
                                                     ///< within tolerance; inf if never
  double margin_min = 0;  ///< smallest condition (21) margin along any run
  /// With joint limits, per coordinate: the largest excursion past them over the plants where
  /// the set converges (Constraints::joint_excursion: < 0 inside by that much; NaN for a
  /// coordinate without limits or where it converges nowhere); empty without.
  std::vector<double> joint_excursion;
  /// With velocity limits, per coordinate: the largest peak |q'| over its limit, minus 1, over
  /// the plants where the set converges (Constraints::speed_excess: < 0 under it; NaN for a
  /// coordinate without one or where it converges nowhere); empty without.
  std::vector<double> speed_excess;
  /// Per plant: the set converges there and leaves a joint's limits or exceeds its velocity.
  std::vector<char> outside_limits;
  std::vector<double> ise_per_plant;  ///< every plant in order; NaN where the run diverged
  std::vector<double> rms_per_plant;  ///< settled RMS error (all coordinates) per plant; NaN ditto
  std::vector<std::vector<double>> peak_per_plant;  ///< [plant][coordinate]; NaN ditto
};

/// What compare's and verify's results are tables over: the gain sets (their labels and gains),
/// the problem's cases, the objective's modes and the plant's coordinates.
struct ResultAxes {
  std::vector<std::string> sets, cases, modes, coordinates;
  std::vector<std::vector<control::Design<double>>> gains;  ///< [set][case]
};
/// The axes of `sets` on `problem`'s cases in `spec`'s modes.
ResultAxes result_axes(const sim::Problem& problem, const EvalSpec& spec,
                       const std::vector<LabelledGains>& sets);

struct Comparison : ResultAxes {
  std::string plant_set;  ///< "validation", "true plant", ...
  int plants = 0;
  std::vector<int> common;                      ///< per (case, mode)
  std::vector<std::vector<CompareCell>> cells;  ///< [set][case * modes + mode]
  double recovery_tolerance = sim::kRecoveryTolerance;

  const CompareCell& at(int set, int c, int m) const { return cells[set][c * modes.size() + m]; }
};

/// A 95 % interval of a ratio (NaN without plants to resample).
struct Interval {
  double lo = std::numeric_limits<double>::quiet_NaN(), hi = lo;
};

/// How set `a` fares against a reference set `b` on one (case, mode), over the plants where
/// every compared set converges: the ratios a / b of the mean ISE, of the worst plant's ISE, of
/// the mean settled RMS error (all coordinates) and of the peak |u| per coordinate (the largest
/// over those plants), each with a 95 % interval from a paired bootstrap over the plants. `a`
/// dominates when it diverges nowhere, has the lower mean ISE and no higher peak on any
/// coordinate.
struct Dominance {
  int case_index = 0, mode_index = 0;
  int diverged = 0, diverged_reference = 0;
  double ise_ratio = 0, worst_ratio = 0, rms_ratio = 0;
  std::vector<double> peak_ratio;
  Interval ise_ci, worst_ci, rms_ci;
  std::vector<Interval> peak_ci;

  bool dominates() const;
};

/// Set `a` against set `b`, per (case, mode), case-major; the bootstrap draws `resamples`
/// resamples of the plants from a stream seeded by `seed` (the same inputs give the same
/// intervals).
std::vector<Dominance> dominance(const Comparison& c, int a, int b, int resamples = 2000,
                                 std::uint64_t seed = 1);
/// Whether every (case, mode) of `d` dominates.
bool dominates_everywhere(const std::vector<Dominance>& d);

/// Runs every gain set on every (case, mode, plant) and tabulates the metrics.
Comparison compare(const sim::Problem& problem, const EvalSpec& spec,
                   const std::vector<LabelledGains>& sets, const std::vector<PlantSample>& plants,
                   const std::string& plant_set, int threads = 0);

/// The problem's own gains (per case), labelled "problem gains".
LabelledGains problem_gains(const sim::Problem& problem);
/// `sets` on the problem's validation plants (if it has any), then on its true plant: what the
/// compare command tabulates.
std::vector<Comparison> compare_standard(const sim::Problem& problem, const EvalSpec& spec,
                                         const std::vector<LabelledGains>& sets, int threads = 0);

/// One comparison's verdict in a few numbers, over its (case, mode)s: the largest mean-ISE,
/// worst-plant-ISE, settled-RMS and peak |u| ratios, the mean of the mean-ISE ratios and the
/// divergences of the set (where the reference diverges everywhere, NaN ratios are skipped).
struct VerdictSummary {
  double ise_ratio_max = 0, ise_ratio_mean = 0, worst_ratio_max = 0, rms_ratio_max = 0,
         peak_ratio_max = 0;
  int diverged = 0;
};
VerdictSummary summarise(const std::vector<Dominance>& verdict);

/// Whether to adopt set `a` over the reference (the last set) on comparisons `cmps`: in every
/// (case, mode) it diverges nowhere, has a lower mean ISE and a worst plant no costlier, and its
/// peak |u| ratios stay within `budget` on a single plant (the true one) and within `unseen` on
/// a set of plants (0: no peak condition), its peak |u_i| on every plant where it converges
/// within `peak_limit[i]` (absolute; 0 or none: no limit), and its mean settled RMS error within
/// `settled` x the reference's (0: no settled condition); else the reasons, one line each.
/// A criterion on which a set is worse than the reference, whatever the rule decided: its
/// largest ratio over every comparison, (case, mode) and coordinate, and where that is.
struct Worse {
  /// "divergence", "mean ISE", "worst-plant ISE", "settled RMS", "peak |u_x|"
  std::string criterion;
  double ratio = 0;   ///< the set's value over the reference's, > 1 (divergence: plants more)
  std::string where;  ///< "case_I continuous, validation"
};
struct Adoption {
  bool adopt = true;
  double settled = 0;  ///< the settled-RMS allowance it was judged by
  std::vector<std::string> reasons;
  std::vector<Worse> worse;  ///< divergence first, then the largest ratio first
};
/// "worse on: settled RMS 2.65x (case_I continuous, validation), ..." or "worse on: nothing".
std::string worse_line(const std::vector<Worse>& worse);
Adoption adoption(const std::vector<Comparison>& cmps, int a, double budget, double unseen,
                  const std::vector<double>& peak_limit = {}, double settled = 0);
/// The same with a problem's budgets: peak_u_relative on the true plant, peak_u_unseen (or
/// peak_u_relative) on plant sets, the absolute peak_u everywhere, settled RMS no worse than the
/// reference's (or within settled_rms_unseen, else settled_rms_relative, when the problem sets
/// one); and with joint limits, no converged run of `a` past them.
Adoption adoption(const std::vector<Comparison>& cmps, int a, const Constraints& con);
/// The verdict's run of the whole uncertainty box (verify's worst-case search and certificate,
/// sized to a share of the tune's rollouts): where the tuned set diverges.
struct BoxCheck {
  bool run = false;
  std::string not_run;  ///< why not: "--no-box", "interrupted", "the problem has no box"
  int search_plants = 0, certificate_plants = 0;  ///< per (case, mode)
  /// "(case mode)" where the search found a diverging plant, each with the plant's parameters
  std::vector<std::string> diverging;
  int certificate_diverged = 0;    ///< the most certificate plants diverging in one (case, mode)
  double certificate_allowed = 0;  ///< the fraction of them allowed (constraints)
  double divergence_bound = 0;     ///< Clopper-Pearson bound on P(divergence), worst (case, mode)
  /// With joint or velocity limits (else false and 0): the most certificate plants converging
  /// outside them in one (case, mode), allowed as divergence is (a robot's reflex stops it).
  bool limits = false;
  int certificate_outside = 0;
  double beta = 1e-3;
  long long rollouts = 0;
  double seconds = 0;
};
/// The tuned gains rounded to 3 significant digits and each free parameter +-1 %, on the
/// validation plants and the true plant.
struct Neighbourhood {
  bool run = false;
  int designs = 0;
  std::vector<std::string> diverged, lost;  ///< neighbours that diverge, that lose the verdict
  double worst_ise_ratio = 0;  ///< the largest mean-ISE ratio to the reference of any neighbour
  std::string worst;           ///< which ("alpha2 +1%", "rounded")
};
/// The verdict of a tuning run (app::verdict decides it): the tuned gains (set 0) against the
/// problem's own (the last set) on the validation plants and the true plant, the box and the
/// neighbourhood, and whether to adopt them.
/// A gain set's learned loop on the true plant in one case and mode: its poles at the initial
/// gains (k1_0, k2_0) and at the run's last gains (control::continuous_poles, or sampled_poles
/// with the problem's step and delay).
struct LoopPoles {
  std::string case_name, mode, set;
  std::vector<control::LoopPole> start, end;
  bool learning = true;   ///< d_hat learns (alpha_d > 0): 3 poles of its own, else 2
  bool diverged = false;  ///< the run diverged: `end` is at its last gains before that
};

/// LoopPoles of every set on every case and mode, in that order (cases outermost).
std::vector<LoopPoles> loop_poles(const sim::Problem& problem, const std::vector<sim::Mode>& modes,
                                  const std::vector<LabelledGains>& sets);

struct Verdict {
  std::vector<Comparison> comparisons;
  std::vector<LoopPoles> poles;  ///< of the tuned set and the problem's own
  /// With a real loop (sim::RealLoop): the same comparisons on the ideal loop, what a user
  /// compares with (they decide nothing).
  std::vector<Comparison> ideal;
  std::string loop;  ///< the real loop it was judged with, in words; empty: the ideal loop
  Adoption adoption;
  BoxCheck box;
  Neighbourhood neighbourhood;
};

/// "adopt A over B (...): yes" or "...: no" and the reasons, as Markdown.
std::string adoption_markdown(const Adoption& ad, const std::string& a, const std::string& b);

}  // namespace sltune::eval

// What a control engineer signs off: per gain set and (case, mode), the worst plant a search of
// the whole uncertainty box finds (for each coordinate's peak |u|, for the ISE, and a plant on
// which the set diverges), and a scenario certificate: N plants drawn i.i.d. uniform in the box,
// the violations counted, and the Clopper-Pearson bound on the probability of a violation.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sltune/eval/compare.hpp"

namespace sltune::eval {

/// The worst-case search starts at the box's 2^d corners only up to this many dimensions.
inline constexpr int kMaxCornerDims = 10;

/// What a long run is doing: step `done` of `total` starts, described by `what` ("box search",
/// "compass search, case_I sampled", "certificate").
using StepFn = std::function<void(const std::string& what, int done, int total)>;

struct VerifyOptions {
  int search_points = 1024;    ///< Sobol points of the box (after its corners, up to 2^10)
  int polish_iterations = 40;  ///< pattern-search iterations from each target's best point
  double epsilon = 0.01;       ///< the certificate's violation level ...
  double beta = 1e-3;          ///< ... at confidence 1 - beta: N = ceil(ln beta / ln(1 - eps))
  /// A certificate plant violates when the set diverges on it, when its peak |u_i| exceeds the
  /// problem's absolute limit, or when it exceeds budget x the reference set's (the last set's)
  /// worst case over the box, and when it leaves a joint's position or velocity limits
  /// (constraints.joint_limits, velocity_limits). 0: the problem's peak_u_relative; a problem
  /// without one has no relative peak condition (divergence and the absolute limits alone).
  double budget = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  bool certificate = true;  ///< false: the worst-case search alone
  StepFn progress{};        ///< called as each step starts (on the calling thread)
};

/// One point of the uncertainty box: its unit coordinates and what they make of the nominal model.
struct BoxPoint {
  std::vector<double> unit;    ///< in [0, 1]^dims
  std::vector<double> values;  ///< the uncertain parameters, then the disturbance scale if any
};

/// What a set does on one plant of one (case, mode).
struct PlantMetrics {
  bool diverged = false;
  double ise = 0;
  std::vector<double> peak_u;   ///< per coordinate (NaN where diverged)
  bool outside_limits = false;  ///< converged, and left a joint's limits or exceeded its velocity
};

/// The worst plant found for one target: "peak_u:<coordinate>", "ise" (both over the plants
/// where the set converges) or "divergence" (the costliest plant, a diverging one above all).
struct WorstCase {
  std::string target;
  BoxPoint plant;
  PlantMetrics metrics;  ///< there
  double value = 0;      ///< the target's value there (inf: diverges)
};

/// A set on one (case, mode): the worst case per target, the certificate's count.
struct VerifyCell {
  std::vector<WorstCase> worst;  ///< peak_u per coordinate, then ise, then divergence
  int cert_diverged = 0, cert_over_budget = 0, cert_outside_limits = 0, cert_violations = 0;
  double cert_bound = 0;  ///< P(violation) <= this at confidence 1 - beta
};

struct Verification : ResultAxes {
  std::vector<std::string> parameters;         ///< the box's dimensions ("m1", ..., "disturbance")
  std::vector<double> lower, upper;            ///< their ranges
  std::vector<double> nominal;                 ///< their values in the controller's model
  std::vector<std::vector<VerifyCell>> cells;  ///< [set][case * modes + mode]
  VerifyOptions options;
  double budget = 0;               ///< the certificate's relative peak budget (0: none)
  std::vector<double> peak_limit;  ///< per coordinate, absolute (0: none)
  bool joint_limits = false;       ///< leaving a joint's position or velocity limits violates
  int search_plants = 0;           ///< plants the worst-case search ran (per set and (case, mode))
  int corner_plants = 0;           ///< ... of them the box's corners (0 above kMaxCornerDims)
  int certificate_plants = 0;      ///< N
  long long rollouts = 0;
  double seconds = 0;

  const VerifyCell& at(int set, int c, int m) const { return cells[set][c * modes.size() + m]; }
};

/// The number of i.i.d. plants for level epsilon at confidence 1 - beta: ceil(ln b / ln(1 - e)).
int certificate_size(double epsilon, double beta);
/// The one-sided Clopper-Pearson upper limit: the p at which k or fewer violations among n
/// occur with probability beta (for k = 0, 1 - beta^(1/n); 1 for k = n).
double clopper_pearson_upper(int k, int n, double beta);

/// A plant of the box worse for a design than any of a set of plants (adversarial training):
/// where target `target` of (case, mode) reaches `excess` x its worst over the set (inf: the
/// design diverges there and nowhere in the set).
struct WorstPlant {
  PlantSample plant;
  BoxPoint point;
  std::string target;
  int case_index = 0, mode_index = 0;
  double excess = 0;
};

/// Up to `count` plants of the box on which `set` does worse than on every plant of `plants`
/// held to the limits, the largest excess first (one per (case, mode, target), distinct
/// plants); a diverging plant is added for stability (neither scored nor limited). Empty when
/// the search finds none worse by more than `tolerance`.
std::vector<WorstPlant> worst_plants(const sim::Problem& problem, const EvalSpec& spec,
                                     const LabelledGains& set,
                                     const std::vector<PlantSample>& plants, int count,
                                     const VerifyOptions& options, double tolerance = 1e-3);

/// The worst-case search and the certificate of every set (the last one the reference of the
/// certificate's budget). Throws ArgumentError without sets, ConfigError (naming the problem
/// file) when the problem has no uncertainty box.
Verification verify(const sim::Problem& problem, const EvalSpec& spec,
                    const std::vector<LabelledGains>& sets, const VerifyOptions& options = {});

}  // namespace sltune::eval

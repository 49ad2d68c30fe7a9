// Side-by-side comparison of gain sets on a set of true plants: per case and mode, ISE (mean and
// worst over the plants where every compared set converges), settled RMS and max error, peak
// |u|, the response to disturbance pulses, the minimum condition (21) margin and divergences.
#pragma once

#include <string>
#include <vector>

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
  double ise_mean = 0, ise_worst = 0;   ///< weighted ISE over the common plants
  std::vector<double> rms_settled;      ///< per coordinate, mean over the common plants
  std::vector<double> max_settled;      ///< per coordinate, worst over the common plants
  std::vector<double> peak_u;           ///< per coordinate, worst over the common plants
  bool has_pulse = false;
  double pulse_peak_mean = 0, pulse_peak_worst = 0;  ///< max |e| on the pulsed coordinate
  double recovery_mean = 0, recovery_worst = 0;      ///< s from pulse start until |e| stays
                                                     ///< within tolerance; inf if never
  double margin_min = 0;  ///< smallest condition (21) margin along any run
  std::vector<double> ise_per_plant;  ///< every plant in order; NaN where the run diverged
};

struct Comparison {
  std::string plant_set;  ///< "validation", "true plant", ...
  int plants = 0;
  std::vector<std::string> sets, cases, modes, coordinates;
  std::vector<std::vector<control::Design<double>>> gains;  ///< [set][case]
  std::vector<int> common;                              ///< per (case, mode)
  std::vector<std::vector<CompareCell>> cells;          ///< [set][case * modes + mode]
  double recovery_tolerance = sim::kRecoveryTolerance;

  const CompareCell& at(int set, int c, int m) const { return cells[set][c * modes.size() + m]; }
};

/// How set `a` fares against a reference set `b` on one (case, mode), over the plants where
/// every compared set converges: the ratios a / b of the mean ISE and of the peak |u| per
/// coordinate. `a` dominates when it diverges nowhere, has the lower mean ISE and no higher peak
/// on any coordinate.
struct Dominance {
  int case_index = 0, mode_index = 0;
  int diverged = 0, diverged_reference = 0;
  double ise_ratio = 0;
  std::vector<double> peak_ratio;

  bool dominates() const;
};

/// Set `a` against set `b`, per (case, mode), case-major.
std::vector<Dominance> dominance(const Comparison& c, int a, int b);
/// Whether every (case, mode) of `d` dominates.
bool dominates_everywhere(const std::vector<Dominance>& d);

/// Runs every gain set on every (case, mode, plant) and tabulates the metrics.
Comparison compare(const sim::Problem& problem, const EvalSpec& spec,
                   const std::vector<LabelledGains>& sets, const std::vector<PlantSample>& plants,
                   const std::string& plant_set, int threads = 0);

}  // namespace sltune::eval

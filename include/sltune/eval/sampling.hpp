// Model-mismatch sets: the true plants the controller is scored on. Points of the unit cube
// (Sobol, Latin hypercube, uniform, corners) map onto parameter ranges around the nominal model.
// Every stream is seeded from (seed, sample index), so a set is the same on any machine.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sltune/model/any_plant.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::eval {

enum class Sampling { kSobol, kLatinHypercube, kUniform, kCorners };

/// The range of one uncertain physical parameter (index into the plant's parameter array).
struct ParamRange {
  int index = 0;
  double lo = 0, hi = 0;
};

struct SampleSetSpec {
  Sampling method = Sampling::kSobol;
  int count = 16;  ///< ignored for corners (2^dims points)
  std::uint64_t seed = 1;
  bool scored = true;   ///< in the cost ("role: cost", the default)
  bool limited = true;  ///< within the constraints' limits: cost or "role: constraint"
};

struct Uncertainty {
  std::vector<ParamRange> params;
  double disturbance_lo = 1, disturbance_hi = 1;  ///< scale on every case's disturbance
  std::vector<model::AnyPlant> include;           ///< plants always in the training set
  std::vector<std::string> include_names;
  std::vector<SampleSetSpec> training, validation;  ///< each a union of sets
  /// Held out from the optimiser: picks among restarts and calibrates the peak limits (a part of
  /// the training data the cost never sees; never the validation set).
  std::vector<SampleSetSpec> holdout;
  /// Adversarial training (uncertainty.adversarial): after the runs of the pipeline, up to
  /// `adversarial_rounds` times, the worst-case search of the box adds up to `adversarial_plants`
  /// plants worse for the design than every training plant, and the tune goes on from it. The
  /// search: `adversarial_points` Sobol points of the box, then `adversarial_iterations` compass
  /// iterations per target (eval::VerifyOptions' search_points and polish_iterations).
  int adversarial_rounds = 0, adversarial_plants = 0;
  int adversarial_points = 1024, adversarial_iterations = 40;

  int dims() const;
};

/// One true plant of a set, with the scale on the disturbance it sees.
struct PlantSample {
  model::AnyPlant plant;
  double disturbance_scale = 1;
  std::string label;   ///< "true", "train:3", "validation:17", ...
  bool scored = true;  ///< in the cost
  /// Within the per-plant limits (peaks, joint ranges, condition (21) along the run): every
  /// scored plant and a constraint plant ("role: constraint": not in the cost). Neither: a
  /// stability plant ("role: stability"), which only must not diverge.
  bool limited = true;
  /// An included plant (uncertainty.include: the true plant, say), which compare judges on its
  /// own: its relative peak limits are the reference's peaks on it, not the largest over the set.
  bool included = false;
};

/// The plant at unit point `unit` of the box of `u` (the nominal model elsewhere): every
/// sampler's, verify's and the adversarial rounds' one map from [0,1)^dims to plants. Throws
/// ArgumentError for a point of another dimension.
PlantSample box_plant(const sim::Problem& problem, const Uncertainty& u,
                      const std::vector<double>& unit, const std::string& label);

/// `count` points of [0,1)^dims (row-major: point i is [i*dims, (i+1)*dims)).
/// Throws ArgumentError for a negative count or dimension.
std::vector<double> unit_points(Sampling method, int count, int dims, std::uint64_t seed);

/// The plants of a set: `include` plants first (if `with_include`), then those of each spec;
/// labels start with `prefix` ("train", "validation").
std::vector<PlantSample> draw_plants(const sim::Problem& problem, const Uncertainty& u,
                                     const std::vector<SampleSetSpec>& specs, bool with_include,
                                     const std::string& prefix);
/// The training set (with the included plants) and the validation set.
std::vector<PlantSample> training_plants(const sim::Problem& problem, const Uncertainty& u);
std::vector<PlantSample> validation_plants(const sim::Problem& problem, const Uncertainty& u);
std::vector<PlantSample> holdout_plants(const sim::Problem& problem, const Uncertainty& u);

/// A scalar mixing function: the seed of the stream of sample `index`.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t index);

}  // namespace sltune::eval

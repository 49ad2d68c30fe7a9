#include "sltune/eval/sampling.hpp"

#include <boost/random/sobol.hpp>
#include <cmath>
#include <numeric>

#include "sltune/error.hpp"

namespace sltune::eval {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A small portable generator (splitmix64 stream): identical output with every standard library.
class Stream {
 public:
  explicit Stream(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() { return splitmix64(s_++); }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  std::uint64_t below(std::uint64_t n) { return next() % n; }

 private:
  std::uint64_t s_;
};

}  // namespace

int Uncertainty::dims() const {
  return static_cast<int>(params.size()) + (disturbance_hi > disturbance_lo ? 1 : 0);
}

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t index) {
  return splitmix64(splitmix64(seed) ^ (index * 0xD1B54A32D192ED03ull));
}

std::vector<double> unit_points(Sampling method, int count, int dims, std::uint64_t seed) {
  if (dims < 0 || count < 0)
    throw ArgumentError("unit_points: " + std::to_string(count) + " points of " +
                        std::to_string(dims) + " dimensions, expected both >= 0");
  if (method == Sampling::kCorners) count = 1 << dims;
  std::vector<double> pts(static_cast<size_t>(count) * dims);
  if (dims == 0) return pts;
  switch (method) {
    case Sampling::kUniform:
      for (int i = 0; i < count; ++i) {
        Stream s(stream_seed(seed, i));
        for (int j = 0; j < dims; ++j) pts[i * dims + j] = s.uniform();
      }
      break;
    case Sampling::kLatinHypercube:
      // Per dimension, a seeded permutation of the strata and a jitter inside each stratum.
      for (int j = 0; j < dims; ++j) {
        Stream s(stream_seed(seed, 1000003ull * (j + 1)));
        std::vector<int> perm(count);
        std::iota(perm.begin(), perm.end(), 0);
        for (int i = count - 1; i > 0; --i) std::swap(perm[i], perm[s.below(i + 1)]);
        for (int i = 0; i < count; ++i) pts[i * dims + j] = (perm[i] + s.uniform()) / count;
      }
      break;
    case Sampling::kSobol: {
      // The Sobol sequence from its first point 0 (Boost's engine starts at the second; its
      // outputs are 64-bit), with a seeded Cranley-Patterson rotation: any 2^m leading points
      // still put one point in each of 2^m bins of every dimension.
      boost::random::sobol engine(dims);
      Stream s(stream_seed(seed, 0xC0FFEE));
      std::vector<double> shift(dims);
      for (double& v : shift) v = s.uniform();
      for (int i = 0; i < count; ++i)
        for (int j = 0; j < dims; ++j) {
          const double u = i == 0 ? 0.0 : std::ldexp(static_cast<double>(engine()), -64);
          const double v = u + shift[j];
          pts[i * dims + j] = v - std::floor(v);
        }
      break;
    }
    case Sampling::kCorners:
      for (int i = 0; i < count; ++i)
        for (int j = 0; j < dims; ++j) pts[i * dims + j] = (i >> j) & 1;
      break;
  }
  return pts;
}

std::vector<PlantSample> training_plants(const sim::Problem& problem, const Uncertainty& u) {
  return draw_plants(problem, u, u.training, true, "train");
}

std::vector<PlantSample> validation_plants(const sim::Problem& problem, const Uncertainty& u) {
  return draw_plants(problem, u, u.validation, false, "validation");
}

std::vector<PlantSample> holdout_plants(const sim::Problem& problem, const Uncertainty& u) {
  return draw_plants(problem, u, u.holdout, false, "holdout");
}

PlantSample box_plant(const sim::Problem& problem, const Uncertainty& u,
                      const std::vector<double>& unit, const std::string& label) {
  if (static_cast<int>(unit.size()) != u.dims())
    throw ArgumentError("box_plant: a point of " + std::to_string(unit.size()) +
                        " coordinates, the box has " + std::to_string(u.dims()));
  PlantSample s{problem.nominal, 1.0, label, true};
  std::visit(
      [&](auto& plant) {
        for (size_t j = 0; j < u.params.size(); ++j) {
          const ParamRange& r = u.params[j];
          plant.p[r.index] = r.lo + (r.hi - r.lo) * unit[j];
        }
      },
      s.plant);
  if (u.disturbance_hi > u.disturbance_lo)
    s.disturbance_scale = u.disturbance_lo + (u.disturbance_hi - u.disturbance_lo) * unit.back();
  return s;
}

std::vector<PlantSample> draw_plants(const sim::Problem& problem, const Uncertainty& u,
                                     const std::vector<SampleSetSpec>& specs, bool with_include,
                                     const std::string& prefix) {
  std::vector<PlantSample> out;
  if (with_include)
    for (size_t i = 0; i < u.include.size(); ++i)
      out.push_back({u.include[i], 1.0, u.include_names[i], true, true, true});
  const int dims = u.dims();
  int label = 0;
  for (const SampleSetSpec& spec : specs) {
    const std::vector<double> pts = unit_points(spec.method, spec.count, dims, spec.seed);
    const int n = dims == 0 ? (spec.method == Sampling::kCorners ? 1 : spec.count)
                            : static_cast<int>(pts.size() / dims);
    for (int i = 0; i < n; ++i) {
      PlantSample s = box_plant(problem, u, {pts.begin() + i * dims, pts.begin() + (i + 1) * dims},
                                prefix + ":" + std::to_string(label++));
      s.scored = spec.scored;
      s.limited = spec.limited;
      out.push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace sltune::eval

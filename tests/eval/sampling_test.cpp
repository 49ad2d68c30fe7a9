// Mismatch samplers: points of the unit cube (Sobol, Latin hypercube, uniform, corners) and the
// plant sets drawn from them. Properties: range, count, determinism, stratification, moments.
#include "sltune/eval/sampling.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/sim/problem.hpp"

namespace {

using sltune::eval::Sampling;
using sltune::eval::unit_points;

constexpr Sampling kRandomised[] = {Sampling::kSobol, Sampling::kLatinHypercube,
                                    Sampling::kUniform};

std::string Name(Sampling s) {
  switch (s) {
    case Sampling::kSobol:
      return "sobol";
    case Sampling::kLatinHypercube:
      return "latin_hypercube";
    case Sampling::kUniform:
      return "uniform";
    case Sampling::kCorners:
      return "corners";
  }
  return "?";
}

// The bin (of `bins` equal bins of [0,1)) that x falls in.
int Bin(double x, int bins) { return static_cast<int>(std::floor(x * bins)); }

TEST(UnitPoints, RefusesANegativeCountOrDimension) {
  for (auto [count, dims] : {std::pair{-1, 3}, std::pair{4, -2}}) {
    try {
      unit_points(Sampling::kSobol, count, dims, 5);
      ADD_FAILURE() << "no ArgumentError for " << count << " points of " << dims;
    } catch (const sltune::ArgumentError& e) {
      EXPECT_NE(std::string(e.what()).find("expected both >= 0"), std::string::npos) << e.what();
    }
  }
}

TEST(UnitPoints, InUnitCubeWithRightCount) {
  for (Sampling s : kRandomised)
    for (int dims : {1, 3, 6})
      for (int count : {1, 7, 64}) {
        SCOPED_TRACE(Name(s) + " dims " + std::to_string(dims) + " count " + std::to_string(count));
        const std::vector<double> p = unit_points(s, count, dims, 5);
        ASSERT_EQ(p.size(), static_cast<size_t>(count * dims));
        for (double v : p) {
          EXPECT_GE(v, 0.0);
          EXPECT_LT(v, 1.0);
        }
      }
}

TEST(UnitPoints, DeterministicPerSeedAndDifferentAcrossSeeds) {
  for (Sampling s : kRandomised) {
    SCOPED_TRACE(Name(s));
    const std::vector<double> a = unit_points(s, 32, 5, 11);
    const std::vector<double> b = unit_points(s, 32, 5, 11);
    const std::vector<double> c = unit_points(s, 32, 5, 12);
    EXPECT_EQ(a, b);  // bitwise
    ASSERT_EQ(a.size(), c.size());
    size_t differ = 0;
    for (size_t i = 0; i < a.size(); ++i) differ += a[i] != c[i];
    EXPECT_GT(differ, a.size() / 2) << "another seed should move (almost) every coordinate";
  }
}

TEST(UnitPoints, PointsAreDistinct) {
  for (Sampling s : kRandomised) {
    SCOPED_TRACE(Name(s));
    const int n = 16, d = 5;
    const std::vector<double> p = unit_points(s, n, d, 3);
    std::set<std::vector<double>> seen;
    for (int i = 0; i < n; ++i)
      seen.insert(std::vector<double>(p.begin() + i * d, p.begin() + (i + 1) * d));
    EXPECT_EQ(seen.size(), static_cast<size_t>(n));
  }
}

TEST(UnitPoints, LatinHypercubeHasOnePointPerStratum) {
  for (int n : {1, 5, 16, 33})
    for (std::uint64_t seed : {1u, 2u, 99u}) {
      SCOPED_TRACE("n " + std::to_string(n) + " seed " + std::to_string(seed));
      const int d = 4;
      const std::vector<double> p = unit_points(Sampling::kLatinHypercube, n, d, seed);
      for (int j = 0; j < d; ++j) {
        std::vector<int> hits(n, 0);
        for (int i = 0; i < n; ++i) {
          const int b = Bin(p[i * d + j], n);
          ASSERT_GE(b, 0);
          ASSERT_LT(b, n);
          ++hits[b];
        }
        for (int k = 0; k < n; ++k) EXPECT_EQ(hits[k], 1) << "dimension " << j << " stratum " << k;
      }
    }
}

// The first 2^m points of a Sobol sequence are a (0, m, 1)-net in every single dimension: each
// coordinate takes every value k / 2^m once. A Cranley-Patterson shift s (mod 1) moves each of
// them by the same amount, so every bin [k/2^m, (k+1)/2^m) still holds exactly one point.
TEST(UnitPoints, SobolPowerOfTwoHasOnePointPerBinInEveryDimension) {
  for (int m : {1, 2, 3, 5})
    for (std::uint64_t seed : {1u, 7u}) {
      SCOPED_TRACE("m " + std::to_string(m) + " seed " + std::to_string(seed));
      const int n = 1 << m, d = 5;
      const std::vector<double> p = unit_points(Sampling::kSobol, n, d, seed);
      std::string bad;
      for (int j = 0; j < d; ++j) {
        std::vector<int> hits(n, 0);
        for (int i = 0; i < n; ++i) ++hits[Bin(p[i * d + j], n)];
        int empty = 0;
        for (int h : hits) empty += h == 0;
        if (empty > 0)
          bad += " dimension " + std::to_string(j) + ": " + std::to_string(empty) + " of " +
                 std::to_string(n) + " bins empty;";
      }
      EXPECT_TRUE(bad.empty()) << bad;
    }
}

TEST(UnitPoints, CornersAreTheDistinctVertices) {
  for (int d : {0, 1, 2, 5}) {
    SCOPED_TRACE("dims " + std::to_string(d));
    // The count argument is ignored for corners.
    const std::vector<double> p = unit_points(Sampling::kCorners, 3, d, 1);
    const int n = 1 << d;
    ASSERT_EQ(p.size(), static_cast<size_t>(n * d));
    std::set<std::vector<double>> seen;
    for (int i = 0; i < n; ++i) {
      std::vector<double> v(p.begin() + i * d, p.begin() + (i + 1) * d);
      for (double x : v) EXPECT_TRUE(x == 0.0 || x == 1.0) << x;
      seen.insert(v);
    }
    if (d > 0) {
      EXPECT_EQ(seen.size(), static_cast<size_t>(n));
    }
  }
}

TEST(UnitPoints, UniformMeanIsOneHalf) {
  const int n = 4096, d = 4;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const std::vector<double> p = unit_points(Sampling::kUniform, n, d, seed);
    for (int j = 0; j < d; ++j) {
      double sum = 0, sum_sq = 0;
      for (int i = 0; i < n; ++i) {
        sum += p[i * d + j];
        sum_sq += p[i * d + j] * p[i * d + j];
      }
      // Mean 1/2 (std of the mean 0.0045), second moment 1/3.
      EXPECT_NEAR(sum / n, 0.5, 0.02) << "seed " << seed << " dim " << j;
      EXPECT_NEAR(sum_sq / n, 1.0 / 3.0, 0.02) << "seed " << seed << " dim " << j;
    }
  }
}

TEST(UnitPoints, UniformDimensionsAreUncorrelated) {
  const int n = 4096, d = 3;
  const std::vector<double> p = unit_points(Sampling::kUniform, n, d, 4);
  for (int a = 0; a < d; ++a)
    for (int b = a + 1; b < d; ++b) {
      double s = 0;
      for (int i = 0; i < n; ++i) s += (p[i * d + a] - 0.5) * (p[i * d + b] - 0.5);
      // Covariance of independent U(0,1): 0, std of the estimate 1/(12 sqrt(n)) = 0.0013.
      EXPECT_NEAR(s / n, 0.0, 0.01) << a << " " << b;
    }
}

// ---------------------------------------------------------------------------------------------
// Plant sets.

sltune::sim::Problem PprProblem() {
  sltune::sim::Problem p;
  p.name = "sampling";
  p.truth = sltune::test::ppr_table1();
  p.nominal = sltune::test::ppr_table2();
  return p;
}

const std::array<double, 5>& Params(const sltune::eval::PlantSample& s) {
  return std::get<sltune::model::PprRobot>(s.plant).p;
}

// m1, m3 and l vary; m2 and J3 keep the nominal value.
sltune::eval::Uncertainty SomeRanges() {
  sltune::eval::Uncertainty u;
  u.params = {{0, 3.0, 5.0}, {2, 10.0, 14.0}, {4, 0.6, 1.0}};
  u.include = {sltune::model::AnyPlant(sltune::test::ppr_table1())};
  u.include_names = {"true"};
  u.training = {{Sampling::kSobol, 8, 1}, {Sampling::kCorners, 0, 1}};
  u.validation = {{Sampling::kUniform, 16, 2}};
  return u;
}

TEST(DrawPlants, IncludedPlantsComeFirstThenSamplesInTheirRanges) {
  const sltune::sim::Problem p = PprProblem();
  const sltune::eval::Uncertainty u = SomeRanges();
  ASSERT_EQ(u.dims(), 3);
  const auto train = sltune::eval::training_plants(p, u);
  ASSERT_EQ(train.size(), 1u + 8u + 8u);  // include, 8 Sobol, 2^3 corners
  EXPECT_EQ(train[0].label, "true");
  EXPECT_EQ(Params(train[0]), sltune::test::ppr_table1().p);
  const auto nominal = sltune::test::ppr_table2().p;
  for (size_t i = 1; i < train.size(); ++i) {
    SCOPED_TRACE(train[i].label);
    EXPECT_EQ(train[i].label.rfind("train:", 0), 0u);
    EXPECT_EQ(train[i].disturbance_scale, 1.0);
    const auto& q = Params(train[i]);
    for (const auto& r : u.params) {
      EXPECT_GE(q[r.index], r.lo);
      EXPECT_LE(q[r.index], r.hi);
    }
    EXPECT_EQ(q[1], nominal[1]);  // m2 has no range
    EXPECT_EQ(q[3], nominal[3]);  // J3 has no range
  }
  // The corners reach both ends of every range.
  for (const auto& r : u.params) {
    int lo = 0, hi = 0;
    for (size_t i = 9; i < train.size(); ++i) {
      lo += std::abs(Params(train[i])[r.index] - r.lo) <= 1e-12 * r.hi;
      hi += std::abs(Params(train[i])[r.index] - r.hi) <= 1e-12 * r.hi;
    }
    EXPECT_EQ(lo, 4) << "parameter " << r.index;
    EXPECT_EQ(hi, 4) << "parameter " << r.index;
  }
}

TEST(DrawPlants, LabelsAndSampledPlantsAreDistinct) {
  const sltune::sim::Problem p = PprProblem();
  const sltune::eval::Uncertainty u = SomeRanges();
  for (const auto& set :
       {sltune::eval::training_plants(p, u), sltune::eval::validation_plants(p, u)}) {
    std::set<std::string> labels;
    std::set<std::array<double, 5>> plants;
    for (const auto& s : set) {
      labels.insert(s.label);
      plants.insert(Params(s));
    }
    EXPECT_EQ(labels.size(), set.size());
    EXPECT_EQ(plants.size(), set.size()) << "two plants of the set are the same";
  }
}

TEST(DrawPlants, DisturbanceScaleIsSampledInItsRange) {
  const sltune::sim::Problem p = PprProblem();
  sltune::eval::Uncertainty u = SomeRanges();
  u.disturbance_lo = 0.5;
  u.disturbance_hi = 2.0;
  ASSERT_EQ(u.dims(), 4);
  const auto train = sltune::eval::training_plants(p, u);
  ASSERT_EQ(train.size(), 1u + 8u + 16u);
  EXPECT_EQ(train[0].disturbance_scale, 1.0);
  std::set<double> scales;
  for (size_t i = 1; i < train.size(); ++i) {
    EXPECT_GE(train[i].disturbance_scale, 0.5);
    EXPECT_LE(train[i].disturbance_scale, 2.0);
    scales.insert(train[i].disturbance_scale);
  }
  EXPECT_GT(scales.size(), 2u);
}

TEST(DrawPlants, ValidationIsIndependentOfTraining) {
  const sltune::sim::Problem p = PprProblem();
  const sltune::eval::Uncertainty u = SomeRanges();
  const auto val = sltune::eval::validation_plants(p, u);
  ASSERT_EQ(val.size(), 16u);  // no included plants
  for (const auto& s : val) EXPECT_EQ(s.label.rfind("validation:", 0), 0u) << s.label;

  // Another training set (or none) leaves the validation set as it was, and vice versa.
  sltune::eval::Uncertainty other = u;
  other.training = {{Sampling::kLatinHypercube, 5, 77}};
  const auto val2 = sltune::eval::validation_plants(p, other);
  ASSERT_EQ(val2.size(), val.size());
  for (size_t i = 0; i < val.size(); ++i) {
    EXPECT_EQ(Params(val[i]), Params(val2[i]));
    EXPECT_EQ(val[i].label, val2[i].label);
  }
  other = u;
  other.validation = {{Sampling::kUniform, 4, 3}};
  const auto t1 = sltune::eval::training_plants(p, u), t2 = sltune::eval::training_plants(p, other);
  ASSERT_EQ(t1.size(), t2.size());
  for (size_t i = 0; i < t1.size(); ++i) EXPECT_EQ(Params(t1[i]), Params(t2[i]));

  // No validation plant is a training plant.
  std::set<std::array<double, 5>> train;
  for (const auto& s : t1) train.insert(Params(s));
  for (const auto& s : val) EXPECT_EQ(train.count(Params(s)), 0u) << s.label;
}

TEST(DrawPlants, NoRangesGiveTheNominalPlant) {
  const sltune::sim::Problem p = PprProblem();
  sltune::eval::Uncertainty u;
  u.training = {{Sampling::kSobol, 3, 1}};
  const auto train = sltune::eval::training_plants(p, u);
  ASSERT_EQ(train.size(), 3u);
  for (const auto& s : train) EXPECT_EQ(Params(s), sltune::test::ppr_table2().p);
}

TEST(StreamSeed, DependsOnSeedAndIndex) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 0; seed < 8; ++seed)
    for (std::uint64_t i = 0; i < 64; ++i) seen.insert(sltune::eval::stream_seed(seed, i));
  EXPECT_EQ(seen.size(), 8u * 64u);
  EXPECT_EQ(sltune::eval::stream_seed(3, 5), sltune::eval::stream_seed(3, 5));
}

}  // namespace

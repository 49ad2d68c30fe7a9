// The tuned-against-reference verdict of `compare`: the rule (no divergence, strictly lower mean
// ISE, no higher peak |u| on any coordinate) on hand-made cells, and a gain set against itself.
#include "sltune/eval/compare.hpp"

#include <gtest/gtest.h>

#include <string>

#include "../test_util.hpp"
#include "sltune/io/compare_report.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"

namespace sltune::test {
namespace {

eval::CompareCell Cell(int diverged, double ise, std::vector<double> peak) {
  eval::CompareCell c;
  c.diverged = diverged;
  c.ise_mean = ise;
  c.peak_u = std::move(peak);
  return c;
}

eval::Comparison TwoSets(const eval::CompareCell& a, const eval::CompareCell& b) {
  eval::Comparison c;
  c.sets = {"a", "b"};
  c.cases = {"case"};
  c.modes = {"continuous"};
  c.coordinates = {"x", "y"};
  c.cells = {{a}, {b}};
  return c;
}

bool Dominates(const eval::CompareCell& a, const eval::CompareCell& b) {
  const auto d = eval::dominance(TwoSets(a, b), 0, 1);
  EXPECT_EQ(d.size(), 1u);
  return d.at(0).dominates();
}

TEST(Dominance, RatiosOfMeanIseAndPeaks) {
  const auto d = eval::dominance(TwoSets(Cell(0, 1.5, {2, 3}), Cell(4, 2.0, {4, 3})), 0, 1);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_DOUBLE_EQ(d[0].ise_ratio, 0.75);
  ASSERT_EQ(d[0].peak_ratio.size(), 2u);
  EXPECT_DOUBLE_EQ(d[0].peak_ratio[0], 0.5);
  EXPECT_DOUBLE_EQ(d[0].peak_ratio[1], 1.0);
  EXPECT_EQ(d[0].diverged, 0);
  EXPECT_EQ(d[0].diverged_reference, 4);
  EXPECT_TRUE(d[0].dominates());  // an equal peak is "no higher"; the reference may diverge
}

TEST(Dominance, NeedsStrictlyLowerIseNoHigherPeakAndNoDivergence) {
  const auto ref = Cell(0, 2.0, {4, 3});
  EXPECT_FALSE(Dominates(Cell(0, 2.0, {1, 1}), ref));         // equal ISE is not lower
  EXPECT_FALSE(Dominates(Cell(0, 1.0, {1, 3.0001}), ref));    // one coordinate higher
  EXPECT_FALSE(Dominates(Cell(1, 1.0, {1, 1}), ref));         // diverged on a plant
  EXPECT_FALSE(Dominates(Cell(0, NAN, {NAN, NAN}), ref));     // no common plant: no verdict
  EXPECT_TRUE(Dominates(Cell(0, 1.9, {3.9, 2.9}), ref));
}

TEST(Dominance, AGainSetAgainstItselfTiesAndDoesNotDominate) {
  const tune::TuneProblem tp = io::load_tune_problem(source_path("tests/data/tiny_tune.yaml"));
  eval::LabelledGains g{"paper", {}};
  for (const auto& c : tp.sim.cases) g.per_case.push_back(c.design);
  eval::LabelledGains same = g;
  same.label = "again";
  const auto plants = eval::validation_plants(tp.sim, tp.eval.uncertainty);
  ASSERT_FALSE(plants.empty());
  const eval::Comparison c = eval::compare(tp.sim, tp.eval, {g, same}, plants, "validation", 2);
  const auto d = eval::dominance(c, 0, 1);
  ASSERT_EQ(d.size(), c.cases.size() * c.modes.size());
  for (const auto& x : d) {
    if (c.common[x.case_index * c.modes.size() + x.mode_index] == 0) continue;
    EXPECT_EQ(x.ise_ratio, 1.0);
    for (double r : x.peak_ratio) EXPECT_EQ(r, 1.0);
    EXPECT_FALSE(x.dominates());
  }
  EXPECT_NE(io::comparison_markdown({c}).find("paper does not dominate again in every case"),
            std::string::npos);
}

}  // namespace
}  // namespace sltune::test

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

// The verdict's settled-error condition: a set that tracks better but settles to a larger error
// than the reference is not adopted, unless the problem accepts that much more
// (constraints.settled_rms_relative), and the verdict says which rule it applied.
TEST(Adoption, SettledErrorNoLargerThanTheReferencesOrWithinTheProblemsAllowance) {
  auto cell = [](double ise, double rms) {
    eval::CompareCell c = Cell(0, ise, {1, 1});
    c.ise_worst = ise;
    c.ise_per_plant = {ise, ise};
    c.rms_per_plant = {rms, rms * 2};  // mean over both plants: 1.5 rms
    c.peak_per_plant = {{1, 1}, {1, 1}};
    return c;
  };
  auto two = [](const eval::CompareCell& a, const eval::CompareCell& b) {
    eval::Comparison c = TwoSets(a, b);
    c.plants = 2;
    return c;
  };
  const eval::Comparison c = two(cell(1.0, 3.0), cell(2.0, 2.0));
  eval::Constraints con;  // no peak budget: only the tracking and settled conditions
  const eval::Adoption strict = eval::adoption({c}, 0, con);
  EXPECT_FALSE(strict.adopt);
  ASSERT_EQ(strict.reasons.size(), 1u);
  EXPECT_NE(strict.reasons[0].find("settled RMS error 1.5 x"), std::string::npos)
      << strict.reasons[0];
  EXPECT_NE(eval::adoption_markdown(strict, "a", "b").find("settled RMS error no larger"),
            std::string::npos);
  con.settled_rms_relative = 1.25;
  const eval::Adoption tight = eval::adoption({c}, 0, con);
  EXPECT_FALSE(tight.adopt);
  ASSERT_EQ(tight.reasons.size(), 1u);
  EXPECT_NE(tight.reasons[0].find("1.5 x the reference's, above 1.25"), std::string::npos)
      << tight.reasons[0];
  con.settled_rms_unseen = 1.6;  // the verdict's allowance over the training one
  EXPECT_TRUE(eval::adoption({c}, 0, con).adopt);
  con.settled_rms_relative = 0;  // alone: the verdict's allowance, no training constraint
  EXPECT_TRUE(eval::adoption({c}, 0, con).adopt);
  con.settled_rms_unseen = 1.4;
  EXPECT_FALSE(eval::adoption({c}, 0, con).adopt);
  con.settled_rms_unseen = 0;
  con.settled_rms_relative = 1.6;
  const eval::Adoption loose = eval::adoption({c}, 0, con);
  EXPECT_TRUE(loose.adopt);
  EXPECT_NE(eval::adoption_markdown(loose, "a", "b").find("accepts more settled error"),
            std::string::npos);
  // No worse once settled: adopted under the default rule.
  EXPECT_TRUE(eval::adoption({two(cell(1.0, 2.0), cell(2.0, 2.0))}, 0, {}).adopt);
}


// Whatever the rule decides, the verdict names every criterion on which the set is worse than
// the reference: its largest ratio over the comparisons, cases, modes and coordinates, and
// where; a divergence the reference does not have first, then the largest ratio first.
TEST(Adoption, NamesEveryCriterionThatGotWorseWithItsLargestRatioAndWhere) {
  auto cell = [](int diverged, double ise, double worst, double rms, std::vector<double> peak) {
    eval::CompareCell c = Cell(diverged, ise, peak);
    c.ise_worst = worst;
    c.ise_per_plant = {ise, ise};
    c.rms_per_plant = {rms, rms};
    c.peak_per_plant = {peak, peak};
    return c;
  };
  auto two_cases = [](std::string name, int plants, std::vector<eval::CompareCell> a,
                      std::vector<eval::CompareCell> b) {
    eval::Comparison c = TwoSets(a[0], b[0]);
    c.plant_set = std::move(name);
    c.plants = plants;
    c.cases = {"A", "B"};
    c.cells = {std::move(a), std::move(b)};
    for (auto& set : c.cells)
      for (auto& x : set) x.ise_per_plant.resize(plants), x.rms_per_plant.resize(plants);
    return c;
  };
  const eval::CompareCell ref = cell(0, 2, 2, 1, {1, 1});
  const eval::Comparison validation =
      two_cases("validation", 2, {cell(0, 1, 1, 2, {1.2, 0.9}), cell(2, 1, 3, 1.5, {1, 1.3})},
                {ref, ref});
  const eval::Comparison true_plant =
      two_cases("true plant", 1, {cell(0, 1, 1, 2.5, {1, 1}), cell(0, 1, 1, 1, {1, 1})},
                {ref, ref});
  const eval::Adoption ad = eval::adoption({validation, true_plant}, 0, eval::Constraints{});
  EXPECT_FALSE(ad.adopt);
  ASSERT_EQ(ad.worse.size(), 5u);
  EXPECT_EQ(eval::worse_line(ad.worse),
            "worse on: divergence on 2 more plant(s) (B continuous, validation), settled RMS 2.5x "
            "(A continuous, true plant), worst-plant ISE 1.5x (B continuous, validation), "
            "peak |u_y| 1.3x (B continuous, validation), peak |u_x| 1.2x (A continuous, "
            "validation)");
  EXPECT_NE(eval::adoption_markdown(ad, "a", "b").find("a against b, " + eval::worse_line(ad.worse)),
            std::string::npos);
  // Better on everything: nothing is worse, and the line says so.
  const eval::Adoption better = eval::adoption(
      {two_cases("validation", 2, {cell(0, 1, 1, 0.5, {1, 1}), cell(0, 1, 1, 1, {0.5, 1})},
                 {ref, ref})},
      0, eval::Constraints{});
  EXPECT_TRUE(better.worse.empty());
  EXPECT_EQ(eval::worse_line(better.worse), "worse on: nothing");
  // A ratio just above 1 keeps the digits that show it is above.
  EXPECT_EQ(eval::worse_line({{"settled RMS", 1.0004, "A continuous, validation"}}),
            "worse on: settled RMS 1.0004x (A continuous, validation)");
}

}  // namespace
}  // namespace sltune::test

// sltune verify: the scenario certificate's arithmetic against the binomial law; the worst-case
// search against re-simulation of the plants it reports (the reference rollout, not the batched
// one that found them) and against an independent uniform sample of the box it must not miss;
// the same answer at any thread count; and the command line.
#include "sltune/eval/verify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "../cli/cli_util.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/verify_report.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::test {
namespace {

/// P(X <= k) for X ~ B(n, p), summed term by term.
double BinomialCdf(int k, int n, double p) {
  double sum = 0, term = std::pow(1 - p, n);  // P(X = 0)
  for (int i = 0; i <= k; ++i) {
    sum += term;
    term *= static_cast<double>(n - i) / (i + 1) * p / (1 - p);
  }
  return sum;
}

TEST(Certificate, SizeIsTheSmallestNWhoseCleanRecordCertifiesEpsilon) {
  // (1 - eps)^N <= beta: N clean plants make a violation rate above eps less likely than beta.
  for (double eps : {0.01, 0.05, 0.1})
    for (double beta : {1e-3, 1e-6, 0.05}) {
      const int n = eval::certificate_size(eps, beta);
      EXPECT_LE(std::pow(1 - eps, n), beta) << eps << " " << beta;
      EXPECT_GT(std::pow(1 - eps, n - 1), beta) << eps << " " << beta;
    }
  EXPECT_EQ(eval::certificate_size(0.01, 1e-3), 688);  // the example
  EXPECT_THROW(eval::certificate_size(0, 1e-3), ArgumentError);
  EXPECT_THROW(eval::certificate_size(0.01, 1), ArgumentError);
}

TEST(Certificate, BoundIsWhereKOrFewerViolationsHaveProbabilityBeta) {
  // Published one-sided 95 % upper limits (Clopper and Pearson 1934; the 90 % two-sided tables).
  EXPECT_NEAR(eval::clopper_pearson_upper(1, 10, 0.05), 0.3942, 5e-5);
  EXPECT_NEAR(eval::clopper_pearson_upper(5, 10, 0.05), 0.7776, 5e-5);
  EXPECT_NEAR(eval::clopper_pearson_upper(0, 688, 1e-3), 1 - std::pow(1e-3, 1.0 / 688), 1e-15);
  EXPECT_NEAR(eval::clopper_pearson_upper(0, 688, 1e-3), 0.01, 1e-4);
  EXPECT_EQ(eval::clopper_pearson_upper(7, 7, 0.1), 1.0);
  double last = 0;
  for (int k = 0; k < 20; ++k) {
    const double e = eval::clopper_pearson_upper(k, 688, 1e-3);
    EXPECT_NEAR(BinomialCdf(k, 688, e), 1e-3, 1e-9) << k;
    EXPECT_GT(e, last) << k;  // more violations, a weaker bound
    last = e;
  }
}

class Verify : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    tp_ = new tune::TuneProblem(io::load_tune_problem(source_path("tests/data/tiny_tune.yaml")));
    tp_->eval.uncertainty.disturbance_lo = 0.5;  // a box with a disturbance dimension too
    tp_->eval.uncertainty.disturbance_hi = 3;
    // Two sets: the problem's own gains, and a timid one (the reference, last).
    eval::LabelledGains timid{"timid", {}};
    for (const auto& c : tp_->sim.cases) {
      control::Design<double> d = c.design;
      d.k1d *= 0.5;
      d.alpha_d *= 0.3;
      timid.per_case.push_back(d);
    }
    sets_ = new std::vector<eval::LabelledGains>{eval::problem_gains(tp_->sim), timid};
    options_.search_points = 32;
    options_.polish_iterations = 12;
    options_.epsilon = 0.1;
    options_.beta = 0.01;
    options_.threads = 2;
    v_ = new eval::Verification(eval::verify(tp_->sim, tp_->eval, *sets_, options_));
  }
  static void TearDownTestSuite() {
    delete v_;
    delete sets_;
    delete tp_;
  }

  static tune::TuneProblem* tp_;
  static std::vector<eval::LabelledGains>* sets_;
  static eval::VerifyOptions options_;
  static eval::Verification* v_;
};
tune::TuneProblem* Verify::tp_ = nullptr;
std::vector<eval::LabelledGains>* Verify::sets_ = nullptr;
eval::VerifyOptions Verify::options_;
eval::Verification* Verify::v_ = nullptr;

TEST_F(Verify, EveryReportedWorstPlantReSimulatesToItsReportedValues) {
  const eval::Verification& v = *v_;
  ASSERT_EQ(v.parameters.size(), 6u);
  EXPECT_EQ(v.parameters.back(), "disturbance");
  const int n = tp_->sim.dof();
  for (size_t s = 0; s < v.sets.size(); ++s)
    for (size_t c = 0; c < v.cases.size(); ++c)
      for (size_t m = 0; m < v.modes.size(); ++m) {
        const auto& worst = v.at(static_cast<int>(s), c, m).worst;
        ASSERT_EQ(worst.size(), static_cast<size_t>(n + 2));
        for (const eval::WorstCase& w : worst) {
          SCOPED_TRACE(v.sets[s] + " " + v.cases[c] + " " + v.modes[m] + " " + w.target);
          // The plant from its reported parameter values, by name, in the reference rollout.
          sim::Problem p = tp_->sim;
          std::visit(
              [&](auto& plant) {
                for (size_t k = 0; k + 1 < v.parameters.size(); ++k)
                  for (size_t i = 0; i < plant.params().size(); ++i)
                    if (plant.params()[i].name == v.parameters[k]) plant.p[i] = w.plant.values[k];
              },
              p.truth);
          for (size_t k = 0; k < v.parameters.size(); ++k) {
            EXPECT_GE(w.plant.values[k], v.lower[k]);
            EXPECT_LE(w.plant.values[k], v.upper[k]);
          }
          sim::Scenario sc = p.cases[c];
          sc.disturbance.scale(w.plant.values.back());
          const auto r =
              sim::simulate(p, sc, (*sets_)[s].per_case[c], tp_->eval.objective.modes[m]);
          ASSERT_EQ(r.diverged, w.metrics.diverged);
          if (r.diverged) {
            EXPECT_EQ(w.value, INFINITY);
            continue;
          }
          // The batched rollout and the reference one round differently; a worst plant is often
          // near divergence (peaks of 1e5 on a converging run), where that grows to ~1e-9.
          constexpr double kTol = 1e-7;
          double ise = 0;
          for (int i = 0; i < n; ++i) ise += tp_->eval.objective.error_weight[i] * r.whole.ise(i);
          EXPECT_NEAR(w.metrics.ise, ise, kTol * ise);
          for (int i = 0; i < n; ++i)
            EXPECT_NEAR(w.metrics.peak_u[i], r.peak_u(i), kTol * r.peak_u(i));
          const double value = w.target == "ise" || w.target == "divergence"
                                   ? ise
                                   : r.peak_u(static_cast<int>(&w - worst.data()));
          EXPECT_NEAR(w.value, value, kTol * value);
        }
      }
}

TEST_F(Verify, NoIndependentUniformPlantIsWorseThanTheWorstFound) {
  const eval::Verification& v = *v_;
  // 128 plants of the box from a stream the search never used.
  const std::vector<double> u = eval::unit_points(eval::Sampling::kUniform, 128, 6, 987654321);
  std::vector<eval::PlantSample> plants;
  for (int i = 0; i < 128; ++i)
    plants.push_back(eval::box_plant(tp_->sim, tp_->eval.uncertainty,
                                     {u.begin() + i * 6, u.begin() + (i + 1) * 6}, "x"));
  const eval::Comparison cmp = eval::compare(tp_->sim, tp_->eval, *sets_, plants, "x", 2);
  const int n = tp_->sim.dof();
  for (size_t s = 0; s < v.sets.size(); ++s)
    for (size_t cm = 0; cm < v.cases.size() * v.modes.size(); ++cm) {
      const auto& worst = v.cells[s][cm].worst;
      const eval::CompareCell& cell = cmp.cells[s][cm];
      for (int p = 0; p < 128; ++p) {
        if (std::isnan(cell.ise_per_plant[p])) {  // diverged: the search must have found one too
          EXPECT_EQ(worst[n + 1].value, INFINITY) << v.sets[s] << " " << cm;
          continue;
        }
        for (int i = 0; i < n; ++i) EXPECT_LE(cell.peak_per_plant[p][i], worst[i].value);
        EXPECT_LE(cell.ise_per_plant[p], worst[n].value);
        EXPECT_LE(cell.ise_per_plant[p], worst[n + 1].value);
      }
    }
}

TEST_F(Verify, CertificateCountsWhatTheBudgetAndDivergenceSay) {
  const eval::Verification& v = *v_;
  EXPECT_EQ(v.certificate_plants, eval::certificate_size(0.1, 0.01));
  ASSERT_GT(tp_->eval.constraints.peak_u_relative, 0);
  EXPECT_EQ(v.budget, tp_->eval.constraints.peak_u_relative);  // it has no peak_u_unseen
  EXPECT_EQ(v.corner_plants, 1 << 6);  // 5 parameters and the disturbance scale
  EXPECT_EQ(v.search_plants, (1 << 6) + options_.search_points);
  for (const auto& per_set : v.cells)
    for (const eval::VerifyCell& cell : per_set) {
      EXPECT_EQ(cell.cert_violations, cell.cert_diverged + cell.cert_over_budget);
      EXPECT_LE(cell.cert_violations, v.certificate_plants);
      EXPECT_DOUBLE_EQ(cell.cert_bound, eval::clopper_pearson_upper(cell.cert_violations,
                                                                    v.certificate_plants, 0.01));
    }
  // A budget no plant can exceed leaves only the divergences; one every plant exceeds makes
  // every converging plant a violation.
  eval::VerifyOptions o = options_;
  o.polish_iterations = 0;
  o.budget = 1e9;
  const eval::Verification loose = eval::verify(tp_->sim, tp_->eval, *sets_, o);
  o.budget = 1e-9;
  const eval::Verification tight = eval::verify(tp_->sim, tp_->eval, *sets_, o);
  for (size_t s = 0; s < loose.cells.size(); ++s)
    for (size_t cm = 0; cm < loose.cells[s].size(); ++cm) {
      EXPECT_EQ(loose.cells[s][cm].cert_over_budget, 0);
      EXPECT_EQ(tight.cells[s][cm].cert_violations, v.certificate_plants);
      EXPECT_EQ(loose.cells[s][cm].cert_diverged, v.cells[s][cm].cert_diverged);
    }
}

// A problem with absolute peak limits and no relative budget (peak_u: {...} or {urdf: F} alone):
// the certificate holds each plant to those limits and to convergence, not to 1 x the
// reference's worst peak, so a stiffer set whose peaks are well above the reference's but within
// the limits has no plant over budget; --budget still adds the relative condition.
TEST_F(Verify, WithAbsoluteLimitsAloneOnlyTheLimitsAndDivergenceAreViolations) {
  eval::EvalSpec spec = tp_->eval;
  spec.constraints.peak_u_relative = 0;
  spec.constraints.peak_u_unseen = 0;
  spec.constraints.peak_u = {1e4, 1e4, 1e4};
  eval::LabelledGains stiff{"stiff", {}};
  for (const auto& c : tp_->sim.cases) {
    control::Design<double> d = c.design;
    d.k1d *= 5;
    d.k2d *= 2;
    stiff.per_case.push_back(d);
  }
  const std::vector<eval::LabelledGains> sets{stiff, eval::problem_gains(tp_->sim)};
  eval::VerifyOptions o = options_;
  o.polish_iterations = 4;
  const eval::Verification v = eval::verify(tp_->sim, spec, sets, o);
  EXPECT_EQ(v.budget, 0);
  // With a budget for unseen plants, the certificate's plants (unseen) are held to it.
  spec.constraints.peak_u_relative = 1.1;
  spec.constraints.peak_u_unseen = 1.25;
  EXPECT_EQ(eval::verify(tp_->sim, spec, sets, o).budget, 1.25);
  const int n = tp_->sim.dof();
  bool above_reference = false;
  for (size_t cm = 0; cm < v.cells[0].size(); ++cm)
    for (int i = 0; i < n; ++i) {
      // The construction: peaks within the limits everywhere the search looked, and above the
      // reference's worst somewhere (the box's worst bounds every plant of it, as tested above).
      ASSERT_LT(v.cells[0][cm].worst[i].value, 1e4);
      above_reference =
          above_reference || v.cells[0][cm].worst[i].value > v.cells[1][cm].worst[i].value;
    }
  ASSERT_TRUE(above_reference);
  o.budget = 1;  // the old default: 1 x the reference's worst case
  const eval::Verification relative = eval::verify(tp_->sim, spec, sets, o);
  int over_relative = 0;
  for (size_t cm = 0; cm < v.cells[0].size(); ++cm) {
    const eval::VerifyCell& cell = v.cells[0][cm];
    EXPECT_EQ(cell.cert_over_budget, 0) << cm;
    EXPECT_EQ(cell.cert_violations, cell.cert_diverged) << cm;
    EXPECT_EQ(relative.cells[0][cm].cert_diverged, cell.cert_diverged) << cm;
    over_relative += relative.cells[0][cm].cert_over_budget;
  }
  EXPECT_GT(over_relative, 0);
  // A limit below every converged run's peak makes each of them a violation.
  spec.constraints.peak_u = {1e-9, 0, 0};
  o.budget = 0;
  const eval::Verification tight = eval::verify(tp_->sim, spec, sets, o);
  for (const auto& per_set : tight.cells)
    for (const eval::VerifyCell& cell : per_set)
      EXPECT_EQ(cell.cert_violations, tight.certificate_plants);

  // The reports say which conditions were applied.
  const std::string md = io::verification_markdown(v);
  EXPECT_NE(md.find("exceeds its absolute limit (x 1e+04, y 1e+04, theta 1e+04)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("No relative peak condition"), std::string::npos) << md;
  EXPECT_EQ(md.find("worst case over the box ("), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(io::verification_json(v));
  EXPECT_EQ(j.at("certificate").at("conditions"),
            nlohmann::json::array({"divergence", "absolute_peak"}));
  EXPECT_TRUE(j.at("certificate").at("budget").is_null());
  const std::string rmd = io::verification_markdown(relative);
  EXPECT_NE(rmd.find("exceeds 1 × the reference's worst case over the box (--budget)"),
            std::string::npos)
      << rmd;
  EXPECT_EQ(rmd.find("No relative peak condition"), std::string::npos);
  EXPECT_EQ(
      nlohmann::json::parse(io::verification_json(relative)).at("certificate").at("conditions"),
      nlohmann::json::array({"divergence", "absolute_peak", "relative_peak"}));
}

// The search's description says what it ran: corners only up to kMaxCornerDims dimensions.
TEST_F(Verify, TheReportSaysWhetherTheSearchRanTheCorners) {
  const std::string md = io::verification_markdown(*v_);
  EXPECT_NE(md.find("(the box's 64 corners and 32 Sobol points)"), std::string::npos) << md;
  eval::Verification wide;
  wide.sets = {"tuned"};
  for (int k = 0; k < 23; ++k) {
    wide.parameters.push_back(std::to_string(k));
    wide.lower.push_back(0);
    wide.upper.push_back(1);
  }
  wide.cells = {{}};
  wide.search_plants = wide.options.search_points;
  const std::string w = io::verification_markdown(wide);
  EXPECT_NE(w.find("a search of 1024 plants (1024 Sobol points; no corners: 23 dimensions, more "
                   "than 10)"),
            std::string::npos)
      << w;
}

// A worst plant of a large box is named by the parameters farthest from the controller's model
// (relative to their range, farthest first), six at most, and a count of the rest off nominal.
TEST(VerifyReport, AWorstPlantOfALargeBoxNamesItsSixFarthestParameters) {
  eval::Verification v;
  v.sets = {"tuned"};
  v.cases = {"c"};
  v.modes = {"sampled"};
  eval::BoxPoint plant;
  for (int k = 0; k < 12; ++k) {
    std::string name = "p";  // not "p" + std::to_string(k): GCC 12's false -Wrestrict
    name += std::to_string(k);
    v.parameters.push_back(name);
    v.lower.push_back(0);
    v.upper.push_back(k == 11 ? 100 : 1);  // p11: off by 2 of a range of 100
    v.nominal.push_back(0.5);
    // p0 and p1 at nominal; the others off by 0.05 k (p11 by 0.02 of its range)
    plant.values.push_back(k < 2 ? 0.5 : k == 11 ? 2.5 : 0.05 * (10 - k));
  }
  v.cells = {{eval::VerifyCell{}}};
  v.cells[0][0].worst.push_back({"ise", plant, {}, 1.0});
  const std::string md = io::verification_markdown(v);
  EXPECT_NE(md.find("| ise | 1 | p10 0, p9 0.05, p8 0.1, p7 0.15, p6 0.2, p5 0.25, and 4 more off "
                    "nominal |"),
            std::string::npos)
      << md;
}

TEST_F(Verify, OneAndTwoThreadsGiveTheSameReport) {
  eval::VerifyOptions o = options_;
  o.threads = 1;
  eval::Verification one = eval::verify(tp_->sim, tp_->eval, *sets_, o);
  one.seconds = v_->seconds;
  EXPECT_EQ(io::verification_json(one), io::verification_json(*v_));
}

TEST_F(Verify, RefusesNoSetsAndNoBox) {
  EXPECT_THROW(eval::verify(tp_->sim, tp_->eval, {}, options_), ArgumentError);
  eval::EvalSpec none = tp_->eval;
  none.uncertainty = {};
  EXPECT_THROW(eval::verify(tp_->sim, none, *sets_, options_), ConfigError);
}

class VerifyCli : public CliTest {
 protected:
  VerifyCli() : CliTest("sltune_verify_cli_test_") {}
};

TEST_F(VerifyCli, WritesTheReportOfBothSets) {
  const RunResult t = Run("tune tests/data/tiny_tune.yaml --max-evals 20 --threads 2 --out " +
                          Quote((dir_ / "tuned").string()));
  ASSERT_EQ(t.code, 0) << t.err;
  const std::string verify = "verify tests/data/tiny_tune.yaml --gains " +
                             Quote((dir_ / "tuned" / "gains.yaml").string()) +
                             " --paper --points 16 --iterations 4 --epsilon 0.2 --beta 0.05";
  const RunResult r = Run(verify + " --tables --out " + Quote((dir_ / "v").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("Clopper"), std::string::npos);
  EXPECT_EQ(ReadFile(dir_ / "v" / "verify.md"), r.out);
  // Without --tables: a line per set, its certificate out of N = ceil(ln 0.05 / ln 0.8) = 14.
  const RunResult summary = Run(verify);
  ASSERT_EQ(summary.code, 0) << summary.err;
  for (const char* set : {"tuned: ", "problem gains: "})
    EXPECT_NE(summary.out.find(std::string("\n") + set), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find(" of 14 violate"), std::string::npos) << summary.out;
  EXPECT_EQ(summary.out.find("Clopper"), std::string::npos) << summary.out;
  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir_ / "v" / "verify.json"));
  EXPECT_EQ(j.at("sets"), nlohmann::json::array({"tuned", "problem gains"}));
  EXPECT_EQ(j.at("certificate").at("plants").get<int>(), eval::certificate_size(0.2, 0.05));
  EXPECT_EQ(j.at("rows").size(), 4u);  // 2 cases x 2 modes
  for (const auto& row : j.at("rows"))
    for (const char* set : {"tuned", "problem gains"})
      for (const char* target : {"peak_u:x", "peak_u:y", "peak_u:theta", "ise", "divergence"})
        EXPECT_TRUE(row.at("sets").at(set).at("worst").contains(target)) << set << " " << target;
}

TEST_F(VerifyCli, BadInputIsOneLineAndExit2) {
  const RunResult box = Run("verify problems/ppr_paper.yaml --paper");
  EXPECT_EQ(box.code, 2);
  EXPECT_TRUE(
      OneErrorLine(box.err, "problems/ppr_paper.yaml: verify: the problem has no uncertainty box"));
  const RunResult sets = Run("verify tests/data/tiny_tune.yaml");
  EXPECT_EQ(sets.code, 2);
  EXPECT_TRUE(OneErrorLine(sets.err, "tests/data/tiny_tune.yaml: verify needs a gain set"));
  const RunResult eps = Run("verify tests/data/tiny_tune.yaml --paper --epsilon 2");
  EXPECT_EQ(eps.code, 2);
  EXPECT_NE(eps.err.find("--epsilon"), std::string::npos) << eps.err;
}

}  // namespace
}  // namespace sltune::test

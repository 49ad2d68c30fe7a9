// sltune_frontier: how close can one SL design come to dominating a problem's own per-case gains
// on a plant set? A measurement, not a tuner: it searches the set it is scored on (by default
// the validation set, i.e. an oracle), so its designs say what is attainable, never what tuning
// achieves. A design is judged against the problem's gains as `sltune compare` judges
// (eval::dominance, over the plants where both converge); its score is the worst, over
// (case, mode), of mean ISE ratio - 1 and peak |u_i| ratio - 1 (each i), plus 0.1 per diverged
// run: negative = the design dominates. The search box is the problem's `design` section;
// condition (21) with the problem's required margin is a hard barrier.
// With --criteria MEAN,WORST,PEAK,TRUE_ISE,TRUE_PEAK the score is instead the worst normalised
// excess over acceptance lines: per (case, mode) on the scored set mean ISE ratio / MEAN,
// worst-plant ISE ratio / WORST and peak ratio / PEAK, and on the true plant (where the
// reference converges) ISE ratio / TRUE_ISE and peak ratio / TRUE_PEAK, each minus 1:
// negative = every line is met.
//
//   sltune_frontier PROBLEM [--cases 0,1,2] [--modes cs] [--training] [--algorithm GN_CRS2_LM]
//                   [--evals N] [--start k1d,k2d,alpha1,alpha2,alpha_d,k1_0,k2_0] [--threads N]
//                   [--criteria 0.85,1,1.15,0.9,1.1] [--polish N]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlopt.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sltune/sltune.hpp"

namespace {

using namespace sltune;
using D = control::Design<double>;

/// Scores designs against the problem's own gains on one plant set.
struct Scorer {
  const sim::Problem& problem;
  const eval::EvalSpec& spec;
  std::vector<eval::PlantSample> plants;
  int threads = 0;
  std::vector<double> criteria;  ///< empty: dominance; else mean, worst, peak, true ISE, true peak
  std::vector<eval::PlantSample> corners;  ///< with criteria: the box's corners, held to PEAK too

  double operator()(const D& d, bool print) const {
    std::vector<eval::LabelledGains> sets{{"design", std::vector<D>(problem.cases.size(), d)},
                                          eval::problem_gains(problem)};
    const eval::Comparison c = eval::compare(problem, spec, sets, plants, "plants", threads);
    if (!criteria.empty()) return lines(d, c, sets, print);
    double worst = -INFINITY;
    int diverged = 0;
    for (const eval::Dominance& v : eval::dominance(c, 0, 1, 0)) {
      diverged += v.diverged;
      const int common = c.common[v.case_index * c.modes.size() + v.mode_index];
      double w = common == 0 ? 10.0 : v.ise_ratio - 1;
      for (double r : v.peak_ratio) w = common == 0 ? w : std::max(w, r - 1);
      worst = std::max(worst, w);
      if (!print) continue;
      std::printf("  %s, %s, %d plants: ISE %+.2f %%, peaks", c.cases[v.case_index].c_str(),
                  c.modes[v.mode_index].c_str(), common, 100 * (v.ise_ratio - 1));
      for (double r : v.peak_ratio) std::printf(" %+.2f %%", 100 * (r - 1));
      std::printf("\n");
    }
    const double score = worst + 0.1 * diverged;
    if (print) std::printf("  diverged runs %d, score %+.3f %%\n", diverged, 100 * score);
    return score;
  }

  /// The --criteria score: the worst normalised excess over the acceptance lines.
  double lines(const D&, const eval::Comparison& c, const std::vector<eval::LabelledGains>& sets,
               bool print) const {
    const eval::Comparison t =
        eval::compare(problem, spec, sets, {{problem.truth, 1.0, "true"}}, "true", threads);
    double worst = -INFINITY;
    int diverged = 0;
    auto line = [&](double ratio, double target, const char* what, const eval::Dominance& v,
                    const char* set) {
      // No plant where both converge (the design diverges where the reference does not): as bad
      // as the dominance score makes it.
      worst = std::max(worst, std::isfinite(ratio) ? ratio / target - 1 : 10.0);
      if (print)
        std::printf("  %s, %s, %s %s: %.4f (line %.3g)\n", c.cases[v.case_index].c_str(),
                    c.modes[v.mode_index].c_str(), set, what, ratio, target);
    };
    for (const eval::Dominance& v : eval::dominance(c, 0, 1, 0)) {
      diverged += v.diverged;
      if (v.diverged_reference == c.plants) continue;  // nothing to compare with
      line(v.ise_ratio, criteria[0], "mean ISE ratio", v, "set");
      line(v.worst_ratio, criteria[1], "worst-plant ISE ratio", v, "set");
      line(*std::max_element(v.peak_ratio.begin(), v.peak_ratio.end()), criteria[2], "peak ratio",
           v, "set");
    }
    if (!corners.empty()) {
      const eval::Comparison k = eval::compare(problem, spec, sets, corners, "corners", threads);
      for (const eval::Dominance& v : eval::dominance(k, 0, 1, 0)) {
        diverged += v.diverged;
        line(*std::max_element(v.peak_ratio.begin(), v.peak_ratio.end()), criteria[2], "peak ratio",
             v, "corners");
      }
    }
    for (const eval::Dominance& v : eval::dominance(t, 0, 1, 0)) {
      diverged += v.diverged;
      if (v.diverged_reference > 0) continue;
      line(v.ise_ratio, criteria[3], "ISE ratio", v, "true plant");
      line(*std::max_element(v.peak_ratio.begin(), v.peak_ratio.end()), criteria[4], "peak ratio",
           v, "true plant");
    }
    const double score = worst + 0.1 * diverged;
    if (print) std::printf("  diverged runs %d, score %+.3f %%\n", diverged, 100 * score);
    return score;
  }
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) out.push_back(t);
  return out;
}

void print_design(const D& d) {
  for (int k = 0; k < D::kSize; ++k) std::printf(" %.6g", d[k]);
  std::printf("\n");
}

struct Search {
  const Scorer& score;
  const tune::DesignSpace& space;
  double required_margin;
  double best;
  std::vector<double> best_x;
  int evals = 0;

  static double objective(const std::vector<double>& x, std::vector<double>&, void* data) {
    auto& s = *static_cast<Search*>(data);
    const D d = s.space.from_x(x.data());
    const bool held = control::condition21_margin(d, d.k1_0, d.k2_0) >= s.required_margin;
    const double v = held ? s.score(d, false) : 1e3;
    ++s.evals;
    if (v < s.best) {
      s.best = v;
      s.best_x = x;
      std::printf("%6d %+.3f %% :", s.evals, 100 * v);
      print_design(d);
      std::fflush(stdout);
    }
    return v;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Best attainable dominance of one design over a problem's own gains (a measurement)"};
  std::string problem, cases_arg, modes = "cs", algorithm = "GN_CRS2_LM", start, criteria;
  bool training = false, with_corners = false;
  int evals = 0, threads = 0, polish = 0;
  app.add_option("problem", problem)->required();
  app.add_option("--cases", cases_arg, "case indices, e.g. 0,1 (default: all)");
  app.add_option("--modes", modes, "c, s or cs");
  app.add_flag("--training", training, "score on the training set instead of the validation set");
  app.add_option("--algorithm", algorithm, "an NLopt algorithm taking bounds only");
  app.add_option("--evals", evals, "search budget; 0 scores the start only");
  app.add_option("--start", start, "7 comma-separated values (default: the first case's gains)");
  app.add_option("--threads", threads);
  app.add_option("--criteria", criteria, "MEAN,WORST,PEAK,TRUE_ISE,TRUE_PEAK acceptance lines");
  app.add_option("--polish", polish, "evaluations of a LN_SBPLX search from the best point");
  app.add_flag("--corners", with_corners,
               "with --criteria: the box's corners held to the PEAK line too (the worst-case "
               "plants of sltune verify, mostly)");
  CLI11_PARSE(app, argc, argv);
  try {
    tune::TuneProblem tp = io::load_tune_problem(problem);
    tp.options.validate(tp.space, tp.eval, problem);
    auto& obj = tp.eval.objective;
    obj.modes.clear();
    if (modes.find('c') != std::string::npos) obj.modes.push_back(sim::Mode::kContinuous);
    if (modes.find('s') != std::string::npos) obj.modes.push_back(sim::Mode::kSampled);
    sim::Problem sub = tp.sim;
    if (!cases_arg.empty()) {
      sub.cases.clear();
      for (const auto& c : split(cases_arg)) sub.cases.push_back(tp.sim.cases.at(std::stoi(c)));
    }
    std::vector<double> lines;
    for (const auto& v : split(criteria)) lines.push_back(std::stod(v));
    if (!lines.empty() && lines.size() != 5)
      throw ConfigError("--criteria", "expected 5 comma-separated ratios");
    std::vector<eval::PlantSample> corners;
    const eval::Uncertainty& u = tp.eval.uncertainty;
    const std::vector<double> unit = eval::unit_points(eval::Sampling::kCorners, 0, u.dims(), 0);
    for (size_t i = 0; with_corners && i < unit.size(); i += u.dims())
      corners.push_back(eval::box_plant(tp.sim, u, {unit.begin() + i, unit.begin() + i + u.dims()},
                                        "corner:" + std::to_string(i / u.dims())));
    const Scorer score{
        sub,
        tp.eval,
        training ? eval::training_plants(tp.sim, u) : eval::validation_plants(tp.sim, u),
        threads,
        lines,
        corners};
    D d0 = sub.cases.front().design;
    const auto values = split(start);
    for (int k = 0; k < D::kSize && k < static_cast<int>(values.size()); ++k)
      d0[k] = std::stod(values[k]);
    tune::DesignSpace& space = tp.space;
    space.start = space.project(d0);
    std::printf("start:");
    print_design(space.start);
    Search s{score, space, tp.eval.constraints.condition21_margin, score(space.start, true),
             space.to_x(space.start)};
    if (evals == 0) return 0;
    nlopt::srand(1);
    nlopt::opt opt(algorithm.c_str(), static_cast<unsigned>(s.best_x.size()));
    opt.set_lower_bounds(space.lower());
    opt.set_upper_bounds(space.upper());
    opt.set_maxeval(evals);
    opt.set_xtol_rel(1e-6);
    opt.set_min_objective(&Search::objective, &s);
    std::vector<double> x = s.best_x;
    double f = 0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception& e) {
      std::printf("nlopt: %s\n", e.what());
    }
    if (polish > 0) {
      nlopt::opt local(nlopt::LN_SBPLX, static_cast<unsigned>(s.best_x.size()));
      local.set_lower_bounds(space.lower());
      local.set_upper_bounds(space.upper());
      local.set_maxeval(polish);
      local.set_xtol_rel(1e-8);
      local.set_initial_step(0.1);
      local.set_min_objective(&Search::objective, &s);
      x = s.best_x;
      try {
        local.optimize(x, f);
      } catch (const std::exception& e) {
        std::printf("nlopt: %s\n", e.what());
      }
    }
    const D b = space.from_x(s.best_x.data());
    std::printf("best after %d evaluations:", s.evals);
    print_design(b);
    score(b, true);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sltune_frontier: %s\n", e.what());
    return 2;
  }
  return 0;
}

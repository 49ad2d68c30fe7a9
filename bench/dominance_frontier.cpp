// sltune_frontier: how close can one SL design come to dominating a problem's own per-case gains
// on a plant set? A measurement, not a tuner: it searches the set it is scored on (by default
// the validation set, i.e. an oracle), so its designs say what is attainable, never what tuning
// achieves. The score of a design is the worst, over (case, mode), of
//   mean ISE / reference mean ISE - 1   and   peak |u_i| / reference peak |u_i| - 1 (each i),
// over the plants where the reference converges (as `sltune compare` judges), plus 0.1 per
// diverged run; negative = the design dominates. Condition (21) (margin 0.1) is a hard barrier;
// k1_0 <= 1 unless --k10-free (above 1, Case II's u_y(0) = k1_0 M^(q0) e(0) exceeds the paper's).
//
//   sltune_frontier PROBLEM [--cases 0,1,2] [--modes cs] [--training] [--algorithm GN_CRS2_LM]
//                   [--evals N] [--start k1d,k2d,alpha1,alpha2,alpha_d,k1_0,k2_0] [--k10-free]
#include <CLI/CLI.hpp>
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "sltune/sltune.hpp"

namespace {

using namespace sltune;
using D = control::Design<double>;

struct Scorer {
  const eval::Evaluator& ev;
  eval::Evaluation ref;
  int cases, modes, dof;

  double operator()(const D& d, bool print) const {
    const eval::Evaluation e = ev.evaluate(d);
    const int np = static_cast<int>(ev.plants().size());
    double worst = -INFINITY;
    int diverged = 0;
    for (int cm = 0; cm < cases * modes; ++cm) {
      double ise = 0, ise_ref = 0;
      int n = 0;
      std::vector<double> peak(dof, 0.0), peak_ref(dof, 0.0);
      for (int p = 0; p < np; ++p) {
        const auto &a = e.jobs[cm * np + p], &b = ref.jobs[cm * np + p];
        diverged += a.diverged;
        if (a.diverged || b.diverged) continue;
        ++n;
        ise += a.ise.sum();
        ise_ref += b.ise.sum();
        for (int i = 0; i < dof; ++i) {
          peak[i] = std::max(peak[i], a.peak_u(i));
          peak_ref[i] = std::max(peak_ref[i], b.peak_u(i));
        }
      }
      if (n == 0) {
        worst = std::max(worst, 10.0);
        continue;
      }
      worst = std::max(worst, ise / ise_ref - 1);
      if (print) std::printf("  case %d mode %d, %d plants: ISE %+.2f %%, peaks", cm / modes, cm % modes, n,
                             100 * (ise / ise_ref - 1));
      for (int i = 0; i < dof; ++i) {
        worst = std::max(worst, peak[i] / peak_ref[i] - 1);
        if (print) std::printf(" %+.2f %%", 100 * (peak[i] / peak_ref[i] - 1));
      }
      if (print) std::printf("\n");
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Best attainable dominance of one design over a problem's own gains (a measurement)"};
  std::string problem, cases_arg = "", modes = "cs", algorithm = "GN_CRS2_LM", start;
  bool training = false, k10_free = false;
  int evals = 0, threads = 0;
  app.add_option("problem", problem)->required();
  app.add_option("--cases", cases_arg, "case indices, e.g. 0,1 (default: all)");
  app.add_option("--modes", modes, "c, s or cs");
  app.add_flag("--training", training, "score on the training set instead of the validation set");
  app.add_option("--algorithm", algorithm, "an NLopt algorithm taking bounds only");
  app.add_option("--evals", evals, "search budget; 0 scores the start only");
  app.add_option("--start", start, "7 comma-separated values (default: the first case's gains)");
  app.add_flag("--k10-free", k10_free, "allow k1_0 up to 20");
  app.add_option("--threads", threads);
  CLI11_PARSE(app, argc, argv);
  try {
    tune::TuneProblem tp = io::load_tune_problem(problem);
    auto& obj = tp.eval.objective;
    obj.modes.clear();
    if (modes.find('c') != std::string::npos) obj.modes.push_back(sim::Mode::kContinuous);
    if (modes.find('s') != std::string::npos) obj.modes.push_back(sim::Mode::kSampled);
    obj.normalise_by_reference = false;
    tp.eval.constraints = {};
    std::vector<int> cases;
    for (const auto& c : split(cases_arg)) cases.push_back(std::stoi(c));
    if (cases.empty())
      for (size_t c = 0; c < tp.sim.cases.size(); ++c) cases.push_back(static_cast<int>(c));
    const auto plants = training ? eval::training_plants(tp.sim, tp.eval.uncertainty)
                                 : eval::validation_plants(tp.sim, tp.eval.uncertainty);
    const eval::Evaluator ev(tp.sim, tp.eval, plants, cases, threads);
    std::vector<D> own;
    for (const auto& c : tp.sim.cases) own.push_back(c.design);
    const Scorer score{ev, ev.evaluate_per_case(own), static_cast<int>(cases.size()),
                       static_cast<int>(obj.modes.size()), tp.sim.dof()};
    D d0 = own[cases[0]];
    const auto values = split(start);
    for (int k = 0; k < D::kSize && k < static_cast<int>(values.size()); ++k) d0[k] = std::stod(values[k]);
    std::printf("start:\n");
    double best = score(d0, true);
    if (evals == 0) return 0;
    const double lo[D::kSize] = {0.1, 0.1, 0.001, 0.001, 0.01, 0.1, 0.1};
    const double hi[D::kSize] = {20, 20, 100, 100, 30, k10_free ? 20.0 : 1.0, 20};
    std::vector<double> x(D::kSize), l(D::kSize), u(D::kSize);
    for (int k = 0; k < D::kSize; ++k) {  // log space
      l[k] = std::log(lo[k]);
      u[k] = std::log(hi[k]);
      x[k] = std::clamp(std::log(d0[k]), l[k], u[k]);
    }
    auto design = [](const std::vector<double>& x) {
      D d;
      for (int k = 0; k < D::kSize; ++k) d[k] = std::exp(x[k]);
      return d;
    };
    struct Search {
      const Scorer& score;
      decltype(design)& to_design;
      double best;
      std::vector<double> best_x;
      int evals = 0;
    } s{score, design, best, x};
    nlopt::srand(1);
    nlopt::opt opt(algorithm.c_str(), D::kSize);
    opt.set_lower_bounds(l);
    opt.set_upper_bounds(u);
    opt.set_maxeval(evals);
    opt.set_xtol_rel(1e-6);
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* data) {
          auto& s = *static_cast<Search*>(data);
          const D d = s.to_design(x);
          const double v = control::condition21_margin(d, d.k1_0, d.k2_0) < 0.1 ? 1e3 : s.score(d, false);
          ++s.evals;
          if (v < s.best) {
            s.best = v;
            s.best_x = x;
            std::printf("%6d %+.3f %% :", s.evals, 100 * v);
            for (int k = 0; k < D::kSize; ++k) std::printf(" %.6g", d[k]);
            std::printf("\n");
            std::fflush(stdout);
          }
          return v;
        },
        &s);
    double f = 0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception& e) {
      std::printf("nlopt: %s\n", e.what());
    }
    std::printf("best after %d evaluations:", s.evals);
    const D b = design(s.best_x);
    for (int k = 0; k < D::kSize; ++k) std::printf(" %.6g", b[k]);
    std::printf("\n");
    score(b, true);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sltune_frontier: %s\n", e.what());
    return 2;
  }
  return 0;
}

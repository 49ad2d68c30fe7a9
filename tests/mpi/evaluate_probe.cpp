// Prints, as hexfloat, every number the Evaluator reduces for a set of `count` plants under each
// aggregation (values, gradients, constraints, peak ratios, per-rollout outcomes, residuals), so
// that a run under mpiexec can be compared byte for byte with a single process.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <string>
#include <vector>

#include "sltune/eval/cluster.hpp"
#include "sltune/sltune.hpp"

using namespace sltune;

namespace {

/// FNV-1a over the bytes of doubles.
struct Hash {
  std::uint64_t h = 1469598103934665603ull;
  void mix(double x) {
    const auto* p = reinterpret_cast<const unsigned char*>(&x);
    for (size_t i = 0; i < sizeof x; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
};

void print(const char* what, const std::vector<double>& v) {
  std::printf("%s", what);
  for (double x : v) std::printf(" %a", x);
  std::printf("\n");
}

void print(const std::string& label, const eval::Evaluation& e) {
  std::printf("== %s\nobjective %a diverged %d\n", label.c_str(), e.objective, e.diverged);
  print("gradient", e.gradient);
  print("constraints", e.constraints);
  for (const auto& g : e.constraint_gradients) print("constraint_gradient", g);
  print("case_mode_cost", e.case_mode_cost);
  print("terms", e.terms);
  print("peak_ratio", e.peak_ratio);
  Hash h;
  for (const auto& j : e.jobs) {
    for (double x : {j.cost, j.t_fail, j.margin_min, static_cast<double>(j.diverged)}) h.mix(x);
    for (int i = 0; i < j.peak_u.size(); ++i) h.mix(j.peak_u(i));
  }
  std::printf("outcomes %zu %016" PRIx64 "\n", e.jobs.size(), h.h);
}

}  // namespace

int main(int argc, char** argv) {
  const cluster::Session session(&argc, &argv);
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s PROBLEM COUNT\n", argv[0]);
    return 2;
  }
  const tune::TuneProblem tp = io::load_tune_problem(argv[1]);
  eval::Uncertainty u = tp.eval.uncertainty;
  u.validation = {{eval::Sampling::kUniform, std::stoi(argv[2]), 7, true}};
  std::vector<eval::PlantSample> plants = eval::validation_plants(tp.sim, u);
  for (size_t p = 0; p < plants.size(); p += 5) plants[p].scored = plants[p].limited = false;  // stability
  const std::vector<control::Design<double>> own = eval::problem_gains(tp.sim).per_case;
  const bool out = cluster::rank() == 0;

  struct Variant {
    std::string name;
    eval::EvalSpec spec;
  };
  std::vector<Variant> variants;
  for (auto [name, kind, param] : {std::tuple{"mean", eval::AggKind::kMean, 0.0},
                                   {"worst", eval::AggKind::kWorst, 0.0},
                                   {"cvar", eval::AggKind::kCvar, 0.8},
                                   {"mean_std", eval::AggKind::kMeanStd, 1.0}}) {
    eval::EvalSpec s = tp.eval;
    s.objective.aggregation = {kind, param};
    s.constraints.condition21_along_run = true;
    s.constraints.worst_cost_relative = 1.2;
    variants.push_back({name, s});
  }
  eval::EvalSpec dom = tp.eval;
  dom.objective.worst_case = dom.objective.dominance = true;
  variants.push_back({"dominance", dom});

  for (const auto& v : variants) {
    eval::Evaluator ev(tp.sim, v.spec, plants);
    ev.set_reference(own);
    const long long before = cluster::bytes_received();
    const eval::Evaluation a = ev.evaluate(tp.space.start, false, false);
    const long long bytes = cluster::bytes_received() - before;
    // A second evaluation splits the blocks by the first one's measured times: other shares,
    // the same bits.
    const eval::Evaluation again = ev.evaluate(tp.space.start, false, false);
    std::fprintf(stderr, "rank %d: %s: %lld bytes received for one evaluation of %d rollouts\n",
                 cluster::rank(), v.name.c_str(), bytes, ev.jobs());
    const eval::Evaluation b = ev.evaluate_per_case(own);
    if (out) print(v.name + " start", a), print(v.name + " again", again), print(v.name + " own", b);
  }
  // Gradients and residuals on the first case, over the first plants.
  plants.resize(std::min<size_t>(plants.size(), 1100));
  eval::Evaluator ev(tp.sim, tp.eval, plants, {0});
  ev.set_reference(own);
  const long long before = cluster::bytes_received();
  const eval::Evaluation g = ev.evaluate(tp.space.start, true, false);
  std::fprintf(stderr, "rank %d: gradient: %lld bytes received for one evaluation of %d rollouts\n",
               cluster::rank(), cluster::bytes_received() - before, ev.jobs());
  std::vector<double> r(ev.num_residuals()), jac(r.size() * 7);
  ev.residuals(tp.space.start, r.data(), jac.data());
  if (out) {
    print("gradient", g);
    Hash h;
    for (const auto* v : {&r, &jac})
      for (double x : *v) h.mix(x);
    std::printf("residuals %zu %016" PRIx64 "\n", r.size(), h.h);
  }
  return 0;
}

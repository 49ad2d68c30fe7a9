#include "sltune/app/verdict.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "sltune/io/outputs.hpp"
#include "sltune/io/tune_report.hpp"
#include "sltune/io/verify_report.hpp"

namespace sltune::app {
namespace {

eval::LabelledGains tuned_gains(const tune::TuneProblem& problem, const tune::TuneResult& r) {
  eval::LabelledGains tuned{"tuned", {}};
  for (const auto& c : problem.sim.cases) {
    const control::Design<double>* d = &r.designs.front();
    for (size_t i = 0; i < r.designs.size(); ++i)
      if (r.case_names[i] == c.name) d = &r.designs[i];
    tuned.per_case.push_back(*d);
  }
  return tuned;
}

double three_digits(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return std::strtod(b, nullptr);
}

/// The tuned set rounded to 3 significant digits, then each free parameter (in every case's
/// design at once) times 1.01 and 0.99.
std::vector<eval::LabelledGains> neighbours(const tune::TuneProblem& problem,
                                            const eval::LabelledGains& tuned) {
  std::vector<eval::LabelledGains> out{{"rounded", tuned.per_case}};
  for (auto& d : out[0].per_case)
    for (int k = 0; k < control::Design<double>::kSize; ++k) d[k] = three_digits(d[k]);
  for (int k = 0; k < control::Design<double>::kSize; ++k) {
    if (problem.space.p[k].fixed) continue;
    for (double f : {1.01, 0.99}) {
      eval::LabelledGains n{
          std::string(control::Design<double>::kNames[k]) + (f > 1 ? " +1%" : " -1%"),
          tuned.per_case};
      for (auto& d : n.per_case) d[k] *= f;
      out.push_back(std::move(n));
    }
  }
  return out;
}

eval::BoxCheck check_box(const tune::TuneProblem& problem, const eval::LabelledGains& tuned,
                         const eval::VerifyOptions& o) {
  eval::BoxCheck b;
  if (problem.eval.uncertainty.dims() == 0) {
    b.not_run = "the problem has no uncertainty box";
    return b;
  }
  const eval::Verification v = eval::verify(problem.sim, problem.eval, {tuned}, o);
  b.run = true;
  b.search_plants = v.search_plants;
  b.certificate_plants = v.certificate_plants;
  b.certificate_allowed = problem.eval.constraints.certificate_divergence;
  b.limits = !problem.eval.constraints.joint_lower.empty() ||
             !problem.eval.constraints.velocity_limit.empty();
  b.beta = o.beta;
  b.rollouts = v.rollouts;
  b.seconds = v.seconds;
  const int nm = static_cast<int>(v.modes.size());
  for (size_t cm = 0; cm < v.cells[0].size(); ++cm) {
    const eval::VerifyCell& cell = v.cells[0][cm];
    const eval::WorstCase& w = cell.worst.back();  // the divergence target
    if (w.metrics.diverged)
      b.diverging.push_back(v.cases[cm / nm] + " " + v.modes[cm % nm] + " at " +
                            io::box_point_text(v, w.plant, " = "));
    b.certificate_diverged = std::max(b.certificate_diverged, cell.cert_diverged);
    b.certificate_outside = std::max(b.certificate_outside, cell.cert_outside_limits);
    b.divergence_bound =
        std::max(b.divergence_bound,
                 eval::clopper_pearson_upper(cell.cert_diverged, v.certificate_plants, o.beta));
  }
  return b;
}

eval::Neighbourhood check_neighbourhood(const tune::TuneProblem& problem,
                                        const eval::LabelledGains& tuned, int threads) {
  std::vector<eval::LabelledGains> sets = neighbours(problem, tuned);
  sets.push_back(eval::problem_gains(problem.sim));
  const std::vector<eval::Comparison> cmps =
      eval::compare_standard(problem.sim, problem.eval, sets, threads);
  eval::Neighbourhood n;
  n.run = true;
  n.designs = static_cast<int>(sets.size()) - 1;
  const int ref = n.designs;
  for (int i = 0; i < n.designs; ++i) {
    bool diverged = false;
    for (const eval::Comparison& c : cmps) {
      for (const eval::CompareCell& cell : c.cells[i]) diverged = diverged || cell.diverged > 0;
      const double r = eval::summarise(eval::dominance(c, i, ref, 0)).ise_ratio_max;
      if (r > n.worst_ise_ratio) {
        n.worst_ise_ratio = r;
        n.worst = sets[i].label;
      }
    }
    if (diverged) {
      n.diverged.push_back(sets[i].label);
      continue;
    }
    const eval::Adoption a = eval::adoption(cmps, i, problem.eval.constraints);
    if (!a.adopt) n.lost.push_back(sets[i].label + " (" + a.reasons.front() + ")");
  }
  return n;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

eval::VerifyOptions box_options(const tune::TuneProblem& problem, double rollouts, int threads) {
  const int cms = static_cast<int>(problem.sim.cases.size() * problem.eval.objective.modes.size());
  const int dims = problem.eval.uncertainty.dims(), targets = problem.sim.dof() + 2;
  const double per = rollouts / std::max(1, cms);  // plant runs per (case, mode)
  eval::VerifyOptions o;
  o.threads = threads;
  const int cert = std::clamp(static_cast<int>(per / 2), 16, eval::certificate_size(0.01, 1e-3));
  // certificate_size(epsilon, beta) = ceil(ln beta / ln(1 - epsilon)) = cert
  o.epsilon = -std::expm1(std::log(o.beta) / (cert - 1e-9));
  const int corners = dims <= 10 ? 1 << dims : 0;
  o.search_points = std::clamp(static_cast<int>(per / 4) - corners, 16, 1024);
  o.polish_iterations =
      std::clamp(static_cast<int>(per / 4 / (2.0 * std::max(1, dims) * targets)), 1, 40);
  return o;
}

VerdictCost verdict_cost(const tune::TuneProblem& problem, bool box) {
  const eval::Uncertainty& u = problem.eval.uncertainty;
  auto count = [&](const std::vector<eval::SampleSetSpec>& sets) {
    double n = 0;
    for (const eval::SampleSetSpec& s : sets)
      n += s.method == eval::Sampling::kCorners ? std::ldexp(1.0, u.dims()) : s.count;
    return n;
  };
  const double training = std::max(1.0, count(u.training) + static_cast<double>(u.include.size()));
  const double judged = count(u.validation) + 1;  // and the true plant
  int free = 0;
  for (const tune::ParamSpace& p : problem.space.p) free += p.fixed ? 0 : 1;
  const double sets = 2 * (problem.sim.settings.loop.active() ? 2 : 1) + (box ? 2 * free + 2 : 0);
  return {sets * judged / training, box ? kBoxShare : 0};
}

eval::Verdict verdict(const tune::TuneProblem& problem, const tune::TuneResult& r, int threads,
                      bool box, const eval::StepFn& progress) {
  const bool ideal_too = problem.sim.settings.loop.active();
  const bool judged = box && !r.interrupted;  // the box and the neighbourhood too
  // verify's steps: the search, a compass search per (case, mode), the certificate
  const int box_steps =
      judged && problem.eval.uncertainty.dims() > 0
          ? 2 + static_cast<int>(problem.sim.cases.size() * problem.eval.objective.modes.size())
          : 0;
  const int steps = 1 + (ideal_too ? 1 : 0) + box_steps + (judged ? 1 : 0);
  int done = 0;
  auto step = [&](const std::string& what) {
    if (progress) progress("verdict: " + what, done, steps);
    ++done;
  };
  const eval::LabelledGains tuned = tuned_gains(problem, r);
  eval::Verdict v;
  step("the validation plants and the true plant");
  v.comparisons = eval::compare_standard(problem.sim, problem.eval,
                                         {tuned, eval::problem_gains(problem.sim)}, threads);
  v.adoption = eval::adoption(v.comparisons, 0, problem.eval.constraints);
  v.poles = eval::loop_poles(problem.sim, problem.eval.objective.modes,
                             {tuned, eval::problem_gains(problem.sim)});
  if (ideal_too) {
    step("the same on the ideal loop");
    sim::Problem ideal = problem.sim;
    ideal.settings.loop = {};
    v.ideal = eval::compare_standard(ideal, problem.eval, {tuned, eval::problem_gains(problem.sim)},
                                     threads);
    v.loop = io::loop_text(problem.sim.settings.loop);
  }
  // A stopped tune is written at once: its best gains are judged on the validation plants.
  if (!box || r.interrupted) {
    v.box.not_run = r.interrupted ? "interrupted" : "--no-box";
    return v;
  }
  eval::VerifyOptions o =
      box_options(problem, kBoxShare * static_cast<double>(r.rollouts), threads);
  const int before = done;
  if (progress)
    o.progress = [&](const std::string& what, int k, int) {
      progress("verdict: " + what, before + k, steps);
    };
  v.box = check_box(problem, tuned, o);
  done = before + box_steps;
  step("the neighbourhood of the gains");
  v.neighbourhood = check_neighbourhood(problem, tuned, threads);
  auto refuse = [&](std::string reason) {
    v.adoption.adopt = false;
    v.adoption.reasons.push_back(std::move(reason));
  };
  for (const std::string& d : v.box.diverging)
    refuse("the box search found a plant on which the tuned gains diverge: " + d);
  if (v.box.run &&
      v.box.certificate_diverged > v.box.certificate_allowed * v.box.certificate_plants)
    refuse(std::to_string(v.box.certificate_diverged) + " of " +
           std::to_string(v.box.certificate_plants) +
           " i.i.d. plants of the box diverge in one (case, mode) (constraints."
           "certificate_divergence allows " +
           io::format_number(v.box.certificate_allowed) + ")");
  if (v.box.run && v.box.certificate_outside > v.box.certificate_allowed * v.box.certificate_plants)
    refuse(std::to_string(v.box.certificate_outside) + " of " +
           std::to_string(v.box.certificate_plants) +
           " i.i.d. plants of the box leave a joint's position or velocity limits in one (case, "
           "mode) (constraints.certificate_divergence allows " +
           io::format_number(v.box.certificate_allowed) + ")");
  if (!v.neighbourhood.diverged.empty())
    refuse("neighbouring gains diverge on the validation plants or the true plant: " +
           joined(v.neighbourhood.diverged));
  return v;
}

}  // namespace sltune::app

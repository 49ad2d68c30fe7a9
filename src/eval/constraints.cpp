// The constraints of an evaluation, each as g <= 0 when met and scaled to be O(1), from the
// designs and the groups' summaries; and the peak ratios against the reference.
#include <cmath>
#include <limits>

#include "evaluator_state.hpp"
#include "sltune/error.hpp"

namespace sltune::eval::detail {
namespace {

struct ConstraintList {
  void add(std::string name, const Jet& g) {
    e.constraint_names.push_back(std::move(name));
    e.constraints.push_back(g.a);
    e.constraint_gradients.push_back(derivative(g, free));
  }

  Evaluation& e;
  const std::vector<int>& free;
};

std::string group_name(const EvaluatorState& st, int g) {
  const Place& p = st.places[g];
  return st.problem().cases[p.c].name + ":" + std::string(sim::to_string(p.mode));
}

void add_condition21(const EvaluatorState& st, const std::vector<Summary>& groups,
                     const std::vector<control::Design<Jet>>& designs, ConstraintList& out) {
  const Constraints& con = st.spec.constraints;
  const double mscale = std::max(1.0, con.condition21_margin);
  Jet g21(-INFINITY);
  for (int c : st.cases) {
    const auto& d = designs[c];
    g21 = std::max(
        g21, (con.condition21_margin - control::condition21_margin(d, d.k1_0, d.k2_0)) / mscale);
  }
  out.add("condition21", g21);
  if (!con.condition21_along_run) return;
  Jet g(-INFINITY);
  for (const Summary& q : groups) g = std::max(g, q.margin);
  out.add("condition21_along_run", g);
}

/// The sampled loop at every sample of every limited training run in the sampled reading keeps
/// its gain margin (control::sampled_loop): minus its smallest margin, <= 0 when met.
void add_sampled_margin(const EvaluatorState& st, const std::vector<Summary>& groups,
                        ConstraintList& out) {
  if (!(st.in.sampled_gain > 0)) return;
  Jet g(-INFINITY);
  for (int i = 0; i < st.groups(); ++i)
    if (st.places[i].mode == sim::Mode::kSampled) g = std::max(g, groups[i].sampled);
  if (std::isfinite(g.a)) out.add("sampled_margin", g);
}

/// Every pole of the learned loop at every sample of every limited training run, in either
/// reading, slower than constraints.bandwidth: minus its smallest margin, <= 0 when met.
void add_bandwidth(const EvaluatorState& st, const std::vector<Summary>& groups,
                   ConstraintList& out) {
  if (!(st.in.bandwidth > 0)) return;
  Jet g(-INFINITY);
  for (const Summary& q : groups) g = std::max(g, q.bandwidth);
  if (std::isfinite(g.a)) out.add("bandwidth", g);
}

/// Per (case, mode, coordinate) with a limit: the largest peak over its limit, minus 1 (none
/// with dominance: it scores the peaks instead).
void add_peak_limits(const EvaluatorState& st, const std::vector<Summary>& groups,
                     ConstraintList& out) {
  if (st.spec.objective.dominance) return;
  const auto names = st.problem().coordinates();
  for (int g = 0; g < st.groups(); ++g)
    for (int i = 0; i < st.dof(); ++i)
      if (groups[g].limited[i])
        out.add("peak_u:" + group_name(st, g) + ":" + names[i], groups[g].excess[i]);
}

/// Per (case, mode, coordinate) with joint limits: the largest excursion past them over the
/// joint's range.
void add_joint_limits(const EvaluatorState& st, const std::vector<Summary>& groups,
                      ConstraintList& out) {
  const Constraints& con = st.spec.constraints;
  if (con.joint_lower.empty()) return;
  const auto names = st.problem().coordinates();
  for (int g = 0; g < st.groups(); ++g)
    for (int i = 0; i < st.dof(); ++i) {
      if (!std::isfinite(con.joint_lower[i]) && !std::isfinite(con.joint_upper[i])) continue;
      out.add("joint_limit:" + group_name(st, g) + ":" + names[i], groups[g].excursion[i]);
    }
}

/// Per (case, mode, coordinate) with a velocity limit: the largest peak |q'| over it, minus 1.
void add_velocity_limits(const EvaluatorState& st, const std::vector<Summary>& groups,
                         ConstraintList& out) {
  const Constraints& con = st.spec.constraints;
  const auto names = st.problem().coordinates();
  for (int g = 0; g < st.groups(); ++g)
    for (int i = 0; i < st.dof(); ++i)
      if (con.limits_velocity(i))
        out.add("velocity_limit:" + group_name(st, g) + ":" + names[i], groups[g].speed[i]);
}

/// Do no harm against the reference in the tail (costs compared unnormalised: the reference's
/// were taken before set_reference rescaled the cases).
void add_worst_costs(const EvaluatorState& st, const std::vector<Summary>& groups,
                     ConstraintList& out) {
  const double relative = st.spec.constraints.worst_cost_relative;
  if (st.reference.empty() || !(relative > 0)) return;
  for (int g = 0; g < st.groups(); ++g) {
    if (!(st.reference.worst[g] > 0)) continue;
    out.add(
        "worst_cost:" + group_name(st, g),
        groups[g].worst_cost * (st.scale_of(g * st.in.size()) / st.reference.worst[g]) - relative);
  }
}

/// No worse once settled: per (case, mode), the settled RMS error summed over the scored plants
/// where both converge, over the reference's sum, minus the allowance.
void add_settled_rms(const EvaluatorState& st, const std::vector<Summary>& groups,
                     ConstraintList& out) {
  const double relative = st.spec.constraints.settled_rms_relative;
  if (st.reference.empty() || !(relative > 0)) return;
  for (int g = 0; g < st.groups(); ++g) {
    const Summary& q = groups[g];
    if (q.reference_rms > 0)
      out.add("settled_rms:" + group_name(st, g), q.settled_rms / q.reference_rms - relative);
  }
}

/// Each diverged run adds 2 - t_fail/T >= 1, so met exactly when none diverges; -0.5 rather
/// than 0 then, because a constraint held at 0 with zero gradient looks active to an optimiser
/// and stalls conservative ones (MMA, CCSAQ: any step would break it).
void add_no_divergence(const EvaluatorState& st, const std::vector<Summary>& groups,
                       ConstraintList& out) {
  if (!st.spec.constraints.no_divergence) return;
  const double horizon = st.problem().settings.horizon();
  double g = 0;
  for (const Summary& q : groups)
    for (double t : q.t_fail) g += 2.0 - t / horizon;
  out.add("no_divergence", Jet(g - 0.5));
}

std::vector<double> peak_ratios(const EvaluatorState& st, const std::vector<Summary>& groups) {
  std::vector<double> out;
  for (int g = 0; g < st.groups(); ++g)
    for (int i = 0; i < st.dof(); ++i) {
      const Summary& q = groups[g];
      out.push_back(q.converged_both > 0 && q.reference_peak[i] > 0
                        ? q.peak[i] / q.reference_peak[i]
                        : std::numeric_limits<double>::quiet_NaN());
    }
  return out;
}

}  // namespace

void add_constraints(const EvaluatorState& st, const std::vector<Summary>& groups,
                     const std::vector<control::Design<Jet>>& designs, Evaluation& e) {
  ConstraintList out{e, st.free};
  add_condition21(st, groups, designs, out);
  add_sampled_margin(st, groups, out);
  add_bandwidth(st, groups, out);
  add_peak_limits(st, groups, out);
  add_joint_limits(st, groups, out);
  add_velocity_limits(st, groups, out);
  add_worst_costs(st, groups, out);
  add_settled_rms(st, groups, out);
  add_no_divergence(st, groups, out);
  if (!st.reference.empty()) e.peak_ratio = peak_ratios(st, groups);
}

}  // namespace sltune::eval::detail

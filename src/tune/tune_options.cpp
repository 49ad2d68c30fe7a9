// The rules a tuning run's options must follow, each in one place: TuneOptions::validate applies
// them all, the problem-file loader applies them where it reads a field, adding its position,
// and tune() the one that needs the start's evaluation (diverging_start_error). What a stage
// is, and why a back-end cannot run it, Stage::parse says (stage.cpp, the back-ends' rows).
#include <algorithm>
#include <sstream>

#include "backend.hpp"
#include "sltune/error.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::tune {

std::string stage_error(const std::string& stage) {
  std::string why;
  Stage::parse(stage, &why);
  return why;
}

std::string stage_error(const std::string& stage, const eval::EvalSpec& spec) {
  std::string why;
  const std::optional<Stage> parsed = Stage::parse(stage, &why);
  if (!parsed) return why;
  const auto spec_error = detail::backend(*parsed).spec_error;
  return spec_error != nullptr ? spec_error(spec) : "";
}

std::string pipeline_error(const std::vector<std::string>& stages, const eval::EvalSpec& spec) {
  const auto& c = spec.constraints;
  const bool peaks = c.peak_u_relative > 0 ||
                     std::any_of(c.peak_u.begin(), c.peak_u.end(), [](double l) { return l > 0; });
  if (!peaks || stages.empty()) return "";
  for (const auto& s : stages)
    if (const auto stage = Stage::parse(s); stage && stage->smooth_constraint_models)
      return s + " builds smooth conservative models of every constraint, and a peak |u| (a " +
             "maximum over the run) is not smooth: on problems/ppr_robust.yaml it ends " +
             "infeasible even after a simplex search; use nlopt:LD_SLSQP as the gradient stage";
  const std::string& last = stages.back();
  if (const auto stage = Stage::parse(last); stage && stage->global)
    return last + " is a global search: it ends where its budget runs out, near the peak " +
           "limits but not on them (on problems/ppr_robust.yaml GN_DIRECT_L ends infeasible, " +
           "GN_ISRES above the problem's own gains); end the pipeline with a local stage, e.g. " +
           "stages: [" + last + ", nlopt:LN_COBYLA]";
  return "";
}

std::string diverging_start_error(const std::vector<std::string>& stages,
                                  const eval::EvalSpec& spec, int diverged) {
  if (!spec.constraints.no_divergence || diverged <= 0 || stages.empty()) return "";
  const std::string& first = stages.front();
  if (const auto stage = Stage::parse(first); !stage || !stage->uses_gradient) return "";
  return first + " follows the gradient, and a diverging rollout has none: the start diverges " +
         "on " + std::to_string(diverged) +
         " training rollout(s), so no_divergence cannot be met from there; run it after a " +
         "derivative-free stage, e.g. stages: [nlopt:LN_SBPLX, " + first + "]";
}

std::vector<std::string> option_names() {
  std::vector<std::string> names;
  const TuneOptions o;
  option_fields(o, [&](const char* name, const auto&, bool) { names.emplace_back(name); });
  return names;
}

std::string TuneOptions::restarts_error(const eval::EvalSpec& spec) const {
  if (restarts > 1 && spec.uncertainty.holdout.empty())
    return "restarts are chosen by how they do on held-out plants; add uncertainty.holdout (a "
           "sample set the optimiser never sees, e.g. {method: sobol, count: 64, seed: 5})";
  return "";
}

std::string combine_error(const eval::Objective& objective) {
  if (objective.dominance && !objective.normalise_by_reference)
    return "'dominance' scores costs against the problem's own gains; expected normalise: "
           "problem_gains";
  return "";
}

std::string condition21_error(const DesignSpace& space, double required) {
  const double best = space.max_condition21_margin();
  if (best > required) return "";
  std::ostringstream s;
  s << "the design bounds exclude condition (21): the largest margin any design in them reaches "
       "is "
    << best << ", constraints.condition21_margin asks for more than " << required;
  return s.str();
}

std::string TuneOptions::field_error(const std::string& field) const {
  if (field == "stages") return stages.empty() ? "expected at least one stage" : "";
  if (field == "max_evals") return max_evals < 1 ? "expected a whole number >= 1" : "";
  if (field == "multistart") return multistart < 1 ? "expected a whole number >= 1" : "";
  if (field == "restarts") return restarts < 1 ? "expected a whole number >= 1" : "";
  if (field == "time_limit") return time_limit >= 0 ? "" : "expected a time >= 0 s";
  if (field == "stall_evals") return stall_evals < 0 ? "expected a whole number >= 0" : "";
  SLTUNE_DEMAND(false);
  return "";
}

void TuneOptions::validate(const DesignSpace& space, const eval::EvalSpec& spec,
                           const std::string& where) const {
  auto check = [&](const std::string& field, const std::string& why) {
    if (!why.empty()) throw ConfigError(where, field + ": " + why);
  };
  for (const char* field :
       {"stages", "max_evals", "multistart", "restarts", "time_limit", "stall_evals"})
    check(std::string("optimizer.") + field, field_error(field));
  check("optimizer.restarts", restarts_error(spec));
  for (const auto& s : stages) check("optimizer", stage_error(s, spec));
  check("optimizer.stages", pipeline_error(stages, spec));
  check("objective.combine", combine_error(spec.objective));
  if (per_case && spec.uncertainty.adversarial_rounds > 0)
    check("uncertainty.adversarial", "searches for one design for all cases; drop --per-case");
  if (std::all_of(space.p.begin(), space.p.end(),
                  [](const ParamSpace& p) { return !p.fixed && p.lo == 0 && p.hi == 0; }))
    check("design",
          "no design space: the problem needs a 'design' section with bounds {min, max} "
          "or {fixed: value} for k1d, k2d, alpha1, alpha2, alpha_d, k1_0, k2_0");
  if (space.free().empty()) check("design", "every design parameter is fixed: nothing to tune");
  for (int k : space.free()) {
    const std::string field = "design." + std::string(control::Design<double>::kNames[k]);
    check(field, space.order_error(k));
    check(field, space.lower_bound_error(k));
  }
  check("design", condition21_error(space, spec.constraints.condition21_margin));
  const bool scored =
      !spec.uncertainty.include.empty() ||
      std::any_of(spec.uncertainty.training.begin(), spec.uncertainty.training.end(),
                  [](const eval::SampleSetSpec& s) { return s.scored; });
  if (!scored)
    check("uncertainty.training",
          "expected at least one training plant in the cost (a sample "
          "set with role cost, or include)");
}

}  // namespace sltune::tune

// The tuning sections of a problem file: uncertainty, objective, constraints, design and
// optimizer. Each rule on the options lives in tune/; the reader applies it where it reads the
// field and adds the field's position.
#include "sltune/io/tune_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <utility>
#include <variant>

#include "design_yaml.hpp"
#include "problem_yaml.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

using detail::check_inertia;
using detail::outside_domain;

/// Fails at `where` with `why`, unless `why` is empty (a rule of tune/ that holds).
void require(const YamlNode& where, const std::string& why) {
  if (!why.empty()) where.fail(why);
}

template <class Plant>
void read_ranges(const YamlNode& n, const sim::Problem& p, eval::Uncertainty& u) {
  const Plant& nominal = std::get<Plant>(p.nominal);
  std::vector<std::string> names;
  for (const auto& s : nominal.params()) names.emplace_back(s.name);
  n.expect_map(names);
  for (const auto& [name, r] : n.entries()) {
    const int i = static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
    eval::ParamRange range{i, 0, 0};
    std::optional<YamlNode> low;  // the node that sets range.lo
    if (r.has("relative")) {
      r.expect_map(detail::keys("uncertainty.parameters (a relative range)"));
      low = r.at("relative", "");
      const double f = low->non_negative();
      range.lo = nominal.p[i] * (1 - f);
      range.hi = nominal.p[i] * (1 + f);
      if (range.lo > range.hi) std::swap(range.lo, range.hi);  // a negative nominal value
    } else {
      r.expect_map(detail::keys("uncertainty.parameters (an absolute range)"));
      low = r.at("min", "the smallest value");
      range.lo = low->number();
      const YamlNode hi = r.at("max", "the largest value");
      range.hi = hi.number();
      if (!(range.hi >= range.lo)) hi.fail("expected max >= min");
    }
    const auto& spec = nominal.params()[i];
    const std::string expected = outside_domain(spec, range.lo);
    if (!expected.empty())
      low->fail("the range of the " + name + " [" + std::string(spec.unit) + "] is [" +
                format_number(range.lo) + ", " + format_number(range.hi) + "]; expected " +
                expected + " for every plant in it");
    u.params.push_back(range);
  }
  if constexpr (Plant::kInertiaCheck == model::InertiaCheck::kDomains) return;
  std::vector<std::vector<double>> values;
  size_t corners = 1;
  for (const eval::ParamRange& r : u.params) {
    values.push_back({r.lo, r.hi});
    if (r.lo < 0 && r.hi > 0) values.back().push_back(0.0);
    corners *= values.back().size();
  }
  for (size_t c = 0; c < corners; ++c) {
    Plant plant = nominal;
    std::vector<std::string> with;
    for (size_t j = 0, rest = c; j < values.size(); rest /= values[j].size(), ++j) {
      const eval::ParamRange& r = u.params[j];
      plant.p[r.index] = values[j][rest % values[j].size()];
      with.push_back(names[r.index] + " = " + format_number(plant.p[r.index]));
    }
    check_inertia(plant, n,
                  "the plant with " + detail::join(with) + " (other parameters nominal) has",
                  "ranges in which every plant has");
  }
}

std::uint64_t read_seed(const YamlNode& n) {
  const long v = n.integer();
  if (v < 0) n.fail("expected a seed >= 0");
  return static_cast<std::uint64_t>(v);
}

/// This machine's memory in bytes: its RAM, or a control group's lower limit on it.
double machine_memory() {
  double bytes = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGESIZE);
  std::ifstream limit("/sys/fs/cgroup/memory.max");
  double cap = 0;
  if (limit >> cap && cap > 0) bytes = std::min(bytes, cap);  // "max" reads as no limit
  return bytes;
}

std::string gigabytes(double bytes) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f GB", bytes / 1e9);
  return s;
}

/// A sample set's count: at least 1, few enough for job indices (int) and for the memory an
/// evaluation of the set needs here (eval::evaluation_bytes).
int read_count(const YamlNode& c, const sim::Problem& p) {
  const long count = c.integer();
  const long most = std::numeric_limits<int>::max() / (2 * static_cast<long>(p.cases.size()));
  if (count < 1 || count > most) c.fail("expected a count from 1 to " + std::to_string(most));
  const double need = eval::evaluation_bytes(p, count), have = machine_memory();
  if (need > have)
    c.fail("expected a count whose evaluation fits in memory: " + std::to_string(count) +
           " plants need about " + gigabytes(need) + ", this machine has " + gigabytes(have));
  return static_cast<int>(count);
}

eval::SampleSetSpec read_sample_set(const YamlNode& n, const sim::Problem& p) {
  n.expect_map(detail::keys("uncertainty sample sets"));
  eval::SampleSetSpec s;
  if (auto r = n.find("role")) {
    const std::string role = r->choice({"cost", "constraint", "stability"});
    s.scored = role == "cost";
    s.limited = role != "stability";
  }
  const std::string m = n.at("method", "sobol, latin_hypercube, uniform or corners")
                            .choice({"sobol", "latin_hypercube", "uniform", "corners"});
  s.method = m == "sobol"             ? eval::Sampling::kSobol
             : m == "latin_hypercube" ? eval::Sampling::kLatinHypercube
             : m == "uniform"         ? eval::Sampling::kUniform
                                      : eval::Sampling::kCorners;
  if (s.method != eval::Sampling::kCorners) {
    s.count = read_count(n.at("count", "the number of plants"), p);
  }
  if (auto seed = n.find("seed")) s.seed = read_seed(*seed);
  return s;
}

eval::Aggregation read_aggregation(const YamlNode& n) {
  const std::string t = n.string();
  const auto colon = t.find(':');
  const std::string kind = t.substr(0, colon);
  eval::Aggregation a;
  auto param = [&](double lo, double hi, const char* what) {
    double v = 0;
    const std::string rest = colon == std::string::npos ? "" : t.substr(colon + 1);
    const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), v);
    if (rest.empty() || ec != std::errc() || end != rest.data() + rest.size() || !(v >= lo) ||
        !(v < hi))
      n.fail("expected " + kind + ":" + what);
    return v;
  };
  if (kind == "mean" && colon == std::string::npos)
    a.kind = eval::AggKind::kMean;
  else if (kind == "worst" && colon == std::string::npos)
    a.kind = eval::AggKind::kWorst;
  else if (kind == "cvar")
    a = {eval::AggKind::kCvar, param(0, 1, "BETA with 0 <= BETA < 1")};
  else if (kind == "mean_std")
    a = {eval::AggKind::kMeanStd, param(0, 1e9, "KAPPA with KAPPA >= 0")};
  else
    n.fail("unknown aggregation '" + t + "'; expected mean, worst, cvar:BETA or mean_std:KAPPA");
  return a;
}

std::vector<double> read_weights(const std::optional<YamlNode>& n,
                                 const std::vector<std::string>& names, double fallback) {
  std::vector<double> w(names.size(), fallback);
  if (!n) return w;
  n->expect_map(names);
  for (const auto& [k, v] : n->entries())
    w[std::find(names.begin(), names.end(), k) - names.begin()] = v.non_negative();
  return w;
}

sim::Mode read_mode(const YamlNode& n) {
  return n.choice({"continuous", "sampled"}) == "sampled" ? sim::Mode::kSampled
                                                          : sim::Mode::kContinuous;
}

bool read_flag(const YamlNode& n) { return n.choice({"true", "false"}) == "true"; }

eval::Uncertainty read_uncertainty(const YamlNode& un, const sim::Problem& p) {
  un.expect_map(detail::keys("uncertainty"));
  eval::Uncertainty u;
  if (auto ps = un.find("parameters"))
    std::visit([&](const auto& plant) { read_ranges<std::decay_t<decltype(plant)>>(*ps, p, u); },
               p.truth);
  if (auto ds = un.find("disturbance_scale")) {
    ds->expect_map(detail::keys("uncertainty.disturbance_scale"));
    u.disturbance_lo = ds->at("min", "the smallest scale").non_negative();
    const YamlNode hi = ds->at("max", "the largest scale");
    u.disturbance_hi = hi.number();
    if (!(u.disturbance_hi >= u.disturbance_lo)) hi.fail("expected max >= min");
  }
  if (auto inc = un.find("include"))
    for (const YamlNode& i : inc->items("plants ('true' or 'nominal')")) {
      const std::string which = i.choice({"true", "nominal"});
      u.include.push_back(which == "true" ? p.truth : p.nominal);
      u.include_names.push_back(which);
    }
  auto sets = [&](const YamlNode& n) {
    if (!n.is_sequence()) return std::vector<eval::SampleSetSpec>{read_sample_set(n, p)};
    std::vector<eval::SampleSetSpec> out;
    for (const YamlNode& i : n.items("sample sets {method, count, seed}"))
      out.push_back(read_sample_set(i, p));
    return out;
  };
  if (auto t = un.find("training")) u.training = sets(*t);
  if (auto v = un.find("validation")) u.validation = sets(*v);
  if (auto h = un.find("holdout")) u.holdout = sets(*h);
  if (auto a = un.find("adversarial")) {
    a->expect_map(detail::keys("uncertainty.adversarial"));
    auto count = [&](const char* key, const char* what, long least, long most) {
      const YamlNode n = a->at(key, what);
      const long v = n.integer();
      if (v < least || v > most)
        n.fail("expected an integer from " + std::to_string(least) + " to " + std::to_string(most));
      return static_cast<int>(v);
    };
    u.adversarial_rounds = count("rounds", "the rounds of the worst-case search", 1, 20);
    u.adversarial_plants = count("plants", "the plants each round adds", 1, 64);
    if (a->find("points"))
      u.adversarial_points = count("points", "the search's Sobol points", 1, 65536);
    if (a->find("iterations"))
      u.adversarial_iterations = count("iterations", "the search's compass iterations", 0, 40);
    if (u.dims() == 0) a->fail("adversarial: needs uncertainty.parameters (a box to search)");
  }
  return u;
}

eval::Objective read_objective(const std::optional<YamlNode>& on, const sim::Problem& p) {
  const std::vector<std::string> coords = p.coordinates();
  std::vector<std::string> case_names;
  for (const auto& c : p.cases) case_names.push_back(c.name);
  eval::Objective obj;
  obj.modes = {p.settings.mode};
  obj.error_weight = read_weights(std::nullopt, coords, 1.0);
  obj.effort_weight = read_weights(std::nullopt, coords, 0.0);
  obj.case_weight = read_weights(std::nullopt, case_names, 1.0);
  if (!on) return obj;
  on->expect_map(detail::keys("objective"));
  if (auto nz = on->find("normalise"))
    obj.normalise_by_reference = nz->choice({"reference", "problem_gains"}) == "problem_gains";
  if (auto cb = on->find("combine")) {
    const std::string c = cb->choice({"mean", "worst", "dominance"});
    obj.worst_case = c != "mean";
    obj.dominance = c == "dominance";
    require(*cb, tune::combine_error(obj));
  }
  if (auto ms = on->find("modes")) {
    obj.modes.clear();
    for (const YamlNode& m : ms->items("modes")) {
      const sim::Mode mode = read_mode(m);
      if (std::find(obj.modes.begin(), obj.modes.end(), mode) != obj.modes.end())
        m.fail("mode listed twice");
      obj.modes.push_back(mode);
    }
    if (obj.modes.empty()) ms->fail("expected at least one mode");
  }
  obj.error_weight = read_weights(on->find("error_weights"), coords, 1.0);
  obj.effort_weight = read_weights(on->find("effort_weights"), coords, 0.0);
  obj.case_weight = read_weights(on->find("case_weights"), case_names, 1.0);
  if (auto a = on->find("aggregate")) obj.aggregation = read_aggregation(*a);
  if (auto d = on->find("divergence_penalty")) obj.divergence_penalty = d->positive();
  return obj;
}

/// `peak_u: urdf`: each joint's <limit effort> of the plant's URDF.
std::vector<double> urdf_efforts(const YamlNode& where, const sim::Problem& p) {
  return std::visit(
      [&](const auto& plant) {
        std::vector<double> limit;
        if constexpr (requires { plant.model->limits; }) {
          for (int i = 0; i < plant.kDof; ++i) {
            const double effort = plant.model->limits[i].effort;
            if (!(effort > 0))
              where.fail("joint '" + plant.model->joints[i] + "' of " + plant.model->file +
                         (plant.model->mjcf
                              ? " has no actuator with a forcerange (or a motor with a ctrlrange)"
                              : " has no <limit effort>") +
                         "; expected one per joint for peak_u: urdf");
            limit.push_back(effort);
          }
        } else {
          where.fail(
              "peak_u: urdf needs a plant read from a URDF or MJCF (plant.model: urdf or mjcf)");
        }
        return limit;
      },
      p.truth);
}

/// `joint_limits: true`: each joint's <limit lower upper> of the plant's URDF (none for a
/// continuous joint).
void read_joint_limits(const YamlNode& where, const sim::Problem& p, eval::Constraints& con) {
  std::visit(
      [&](const auto& plant) {
        if constexpr (requires { plant.model->limits; }) {
          const double inf = std::numeric_limits<double>::infinity();
          for (size_t i = 0; i < plant.model->limits.size(); ++i) {
            const model::UrdfLimit& l = plant.model->limits[i];
            if (l.bounded && !(l.lower < l.upper))
              where.fail("joint '" + plant.model->joints[i] + "' of " + plant.model->file +
                         " has the range " + detail::short_number(l.lower) + " to " +
                         detail::short_number(l.upper) +
                         "; expected lower < upper for joint_limits: true");
            con.joint_lower.push_back(l.bounded ? l.lower : -inf);
            con.joint_upper.push_back(l.bounded ? l.upper : inf);
          }
          if (std::none_of(plant.model->limits.begin(), plant.model->limits.end(),
                           [](const model::UrdfLimit& l) { return l.bounded; }))
            where.fail("no joint of " + plant.model->file +
                       (plant.model->mjcf ? " is limited (a range)" : " has <limit lower upper>") +
                       " (all are continuous); expected at least one for joint_limits: true");
        } else {
          where.fail(
              "joint_limits: true needs a plant read from a URDF or MJCF (plant.model: urdf or "
              "mjcf)");
        }
      },
      p.truth);
}

/// `velocity_limits: true`: each joint's <limit velocity> of the plant's URDF (none for a joint
/// without one).
void read_velocity_limits(const YamlNode& where, const sim::Problem& p, eval::Constraints& con) {
  std::visit(
      [&](const auto& plant) {
        if constexpr (requires { plant.model->limits; }) {
          for (const model::UrdfLimit& l : plant.model->limits)
            con.velocity_limit.push_back(std::max(l.velocity, 0.0));
          if (std::none_of(con.velocity_limit.begin(), con.velocity_limit.end(),
                           [](double v) { return v > 0; }))
            where.fail(plant.model->mjcf
                           ? "MJCF gives no joint velocity limits (" + plant.model->file +
                                 "); velocity_limits: true needs a URDF's <limit velocity>"
                           : "no joint of " + plant.model->file +
                                 " has <limit velocity>; expected at least one for "
                                 "velocity_limits: true");
        } else {
          where.fail(
              "velocity_limits: true needs a plant read from a URDF or MJCF (plant.model: urdf or "
              "mjcf)");
        }
      },
      p.truth);
}

eval::Constraints read_constraints(const YamlNode& cn, const sim::Problem& p) {
  cn.expect_map(detail::keys("constraints"));
  eval::Constraints con;
  if (auto m = cn.find("condition21_margin")) con.condition21_margin = m->non_negative();
  if (auto a = cn.find("condition21_along_run")) con.condition21_along_run = read_flag(*a);
  if (auto g = cn.find("sampled_gain_margin")) {
    con.sampled_gain_margin = g->non_negative();
    if (con.sampled_gain_margin > 0 && con.sampled_gain_margin < 1)
      g->fail("expected a gain margin >= 1 (or 0: no sampled-loop constraint)");
  }
  if (auto pu = cn.find("peak_u")) {
    if (!pu->is_map() && pu->string() == "urdf") {
      con.peak_u = urdf_efforts(*pu, p);
    } else if (pu->is_map() && pu->has("urdf")) {  // {urdf: F}: F x the efforts on training
      pu->expect_map(detail::keys("constraints.peak_u (of the URDF)"));
      const YamlNode f = pu->at("urdf", "the fraction of the efforts the training plants get");
      const double fraction = f.positive();
      if (fraction > 1) f.fail("expected a fraction in (0, 1] of the URDF's effort limits");
      con.peak_u_limit = urdf_efforts(*pu, p);
      for (double e : con.peak_u_limit) con.peak_u.push_back(fraction * e);
    } else {
      con.peak_u = read_weights(pu, p.coordinates(), 0.0);
    }
  }
  if (auto r = cn.find("peak_u_relative")) con.peak_u_relative = r->positive();
  if (auto r = cn.find("peak_u_relative_to"))
    con.peak_u_per_plant = r->choice({"set", "plant"}) == "plant";
  if (auto nd = cn.find("no_divergence")) con.no_divergence = read_flag(*nd);
  if (auto u = cn.find("peak_u_unseen")) {
    con.peak_u_unseen = u->positive();
    if (!(con.peak_u_relative > 0) || con.peak_u_unseen < con.peak_u_relative)
      u->fail("expected a ratio >= constraints.peak_u_relative (the budget it relaxes)");
  }
  if (auto c = cn.find("certificate_divergence")) {
    con.certificate_divergence = c->non_negative();
    if (con.certificate_divergence >= 1) c->fail("expected a fraction in [0, 1)");
  }
  if (auto w = cn.find("worst_cost_relative")) con.worst_cost_relative = w->positive();
  if (auto w = cn.find("settled_rms_relative")) con.settled_rms_relative = w->positive();
  if (auto u = cn.find("settled_rms_unseen")) {
    con.settled_rms_unseen = u->positive();
    if (con.settled_rms_unseen < con.settled_rms_relative)
      u->fail("expected a ratio >= constraints.settled_rms_relative (the allowance it relaxes)");
  }
  if (auto j = cn.find("joint_limits"); j && read_flag(*j)) read_joint_limits(*j, p, con);
  if (auto v = cn.find("velocity_limits"); v && read_flag(*v)) read_velocity_limits(*v, p, con);
  if (auto b = cn.find("bandwidth")) {
    b->expect_map(detail::keys("constraints.bandwidth"));
    const YamlNode f = b->at("max_hz", "the largest natural frequency of the loop's poles [Hz]");
    con.bandwidth_hz = f.positive();
    if (p.settings.step * con.bandwidth_hz >= 0.5)
      f.fail("expected a frequency below the sample rate's Nyquist frequency (" +
             detail::short_number(0.5 / p.settings.step) + " Hz)");
  }
  return con;
}

tune::DesignSpace read_design_space(const YamlNode& dn, const eval::Constraints& con) {
  std::vector<std::string> keys = detail::design_names();
  keys.push_back("start");
  dn.expect_map(keys);
  tune::DesignSpace space;
  for (int k = 0; k < tune::DesignSpace::kSize; ++k) {
    const std::string name(control::Design<double>::kNames[k]);
    const YamlNode v = dn.at(name, "{min, max[, scale]} or {fixed: value}");
    auto& ps = space.p[k];
    if (v.has("fixed")) {
      v.expect_map(detail::keys("design (a fixed parameter)"));
      ps.fixed = true;
      const YamlNode fv = v.at("fixed", "");
      ps.value = detail::read_design_value(fv, k);
      space.start[k] = ps.value;
      continue;
    }
    v.expect_map(detail::keys("design (a parameter's box)"));
    ps.lo = v.number("min");
    const YamlNode hi = v.at("max", "the upper bound");
    ps.hi = hi.number();
    require(hi, space.order_error(k));
    if (auto sc = v.find("scale")) ps.log = sc->choice({"log", "linear"}) == "log";
    require(v, space.lower_bound_error(k));
  }
  if (auto st = dn.find("start")) {
    st->expect_map(detail::design_names());
    space.start = detail::read_design(*st);
    for (int k = 0; k < tune::DesignSpace::kSize; ++k)
      if (space.p[k].fixed) space.start[k] = space.p[k].value;  // fixed values win
    space.start_given = true;
    if (!space.contains(space.start)) st->fail("the start point is outside the design bounds");
  }
  require(dn, tune::condition21_error(space, con.condition21_margin));
  return space;
}

tune::TuneOptions read_options(const YamlNode& on, const eval::EvalSpec& spec) {
  on.expect_map(tune::option_names());
  tune::TuneOptions o;
  if (auto st = on.find("stages")) {
    o.stages.clear();
    for (const YamlNode& s : st->items("optimiser stages")) {
      o.stages.push_back(s.string());
      require(s, tune::stage_error(o.stages.back(), spec));
    }
    require(*st, o.field_error("stages"));
    require(*st, tune::pipeline_error(o.stages, spec));
  }
  auto count = [&](const char* key, int& out) {  // the lower bounds are the options' rules
    if (auto v = on.find(key)) {
      const long x = v->integer();
      if (x > 100000000) v->fail("expected a whole number up to 1e8");
      out = static_cast<int>(std::max(x, -1L));
    }
  };
  count("max_evals", o.max_evals);
  count("multistart", o.multistart);
  count("restarts", o.restarts);
  count("threads", o.threads);
  count("stall_evals", o.stall_evals);
  if (auto v = on.find("time_limit")) o.time_limit = v->number();
  for (const char* field : {"max_evals", "multistart", "restarts", "time_limit", "stall_evals"})
    if (auto v = on.find(field)) require(*v, o.field_error(field));
  if (auto v = on.find("restarts")) require(*v, o.restarts_error(spec));
  if (o.threads < 0) on.at("threads", "").fail("expected a whole number >= 0");
  if (auto v = on.find("xtol_rel")) o.xtol_rel = v->non_negative();
  if (auto v = on.find("ftol_rel")) o.ftol_rel = v->non_negative();
  if (auto v = on.find("stall_rel")) o.stall_rel = v->non_negative();
  if (auto v = on.find("seed")) o.seed = read_seed(*v);
  if (auto v = on.find("per_case")) o.per_case = read_flag(*v);
  return o;
}

tune::TuneProblem read_tune_problem(const YamlNode& root) {
  tune::TuneProblem tp;
  tp.sim = detail::read_problem(root);
  if (auto d = root.find("description")) tp.description = d->string();
  if (auto un = root.find("uncertainty")) tp.eval.uncertainty = read_uncertainty(*un, tp.sim);
  tp.eval.objective = read_objective(root.find("objective"), tp.sim);
  if (auto cn = root.find("constraints")) tp.eval.constraints = read_constraints(*cn, tp.sim);
  if (auto dn = root.find("design")) tp.space = read_design_space(*dn, tp.eval.constraints);
  if (auto on = root.find("optimizer")) tp.options = read_options(*on, tp.eval);
  return tp;
}

}  // namespace

tune::TuneProblem load_tune_problem(const std::string& path) {
  return read_tune_problem(load_yaml_file(path));
}

tune::TuneProblem load_tune_problem_text(const std::string& text, const std::string& name) {
  return read_tune_problem(load_yaml_text(text, name));
}

}  // namespace sltune::io

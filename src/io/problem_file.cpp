#include "sltune/io/problem_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <utility>

#include "design_yaml.hpp"
#include "sltune/error.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "sltune/model/plant.hpp"

namespace sltune::io {
namespace {

using model::Domain;

struct Coords {
  std::vector<std::string> names;
  std::vector<bool> angular;

  int index(const std::string& name, const YamlNode& where) const {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<int>(i);
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    where.fail("unknown coordinate '" + name + "'" + suggestion(name, names) +
               "; this plant's coordinates are " + all);
  }
};

/// What a value of `spec` must be ("a positive value", "a value >= 0"), or "" when `x` is one.
std::string outside_domain(const model::ParamSpec& spec, double x) {
  if (spec.domain == Domain::kPositive && !(x > 0)) return "a positive value";
  if (spec.domain == Domain::kNonNegative && !(x >= 0)) return "a value >= 0";
  return "";
}

/// Refuses, at `where`, a plant whose inertia matrix M(q) is not positive definite: "`subject`
/// an inertia matrix ... expected `expected` M(q) > 0 in every configuration".
template <class Plant>
void check_inertia(const Plant& plant, const YamlNode& where, const std::string& subject,
                   const std::string& expected) {
  const double lowest = model::min_inertia_eigenvalue(plant);
  if (!(lowest > 1e-12))
    where.fail(subject + " an inertia matrix M(q) that is not positive definite (smallest "
                         "eigenvalue " + format_number(lowest) + "); expected " + expected +
               " M(q) > 0 in every configuration");
}

template <class Plant>
Plant read_params(const YamlNode& n) {
  std::vector<std::string> names;
  for (const auto& s : Plant::kParams) names.emplace_back(s.name);
  n.expect_map(names);
  Plant plant;
  for (size_t i = 0; i < Plant::kParams.size(); ++i) {
    const auto& spec = Plant::kParams[i];
    const std::string what = "the " + std::string(spec.name) + " [" + std::string(spec.unit) + "]";
    const YamlNode v = n.at(names[i], what.c_str());
    const double x = v.number();
    const std::string expected = outside_domain(spec, x);
    if (!expected.empty()) v.fail("expected " + expected + " for " + what + ", got " + v.string());
    plant.p[i] = x;
  }
  check_inertia(plant, n, "these parameters give", "physical parameters with");
  return plant;
}

/// Per-coordinate values {coord: number}; coordinates not named get `fallback`.
std::vector<double> read_coord_values(const YamlNode& n, const Coords& c, double fallback) {
  if (!n.is_map()) n.fail("expected a mapping from coordinate name to number");
  std::vector<double> v(c.names.size(), fallback);
  n.expect_map(c.names);
  for (const auto& [k, val] : n.entries()) v[c.index(k, val)] = val.number();
  return v;
}

sim::CoordReference read_reference(const YamlNode& n, bool angular) {
  n.expect_map({"unit", "constant", "sin", "cos"});
  double scale = 1;
  if (auto u = n.find("unit")) {
    const std::string unit = angular ? u->choice({"rad", "deg"}) : u->choice({"m"});
    if (unit == "deg") scale = M_PI / 180.0;
  }
  sim::CoordReference r;
  r.offset = scale * n.number("constant", 0.0);
  for (const char* kind : {"sin", "cos"}) {
    auto terms = n.find(kind);
    if (!terms) continue;
    std::vector<YamlNode> list =
        terms->is_sequence() ? terms->items("sinusoids") : std::vector<YamlNode>{*terms};
    for (const YamlNode& t : list) {
      t.expect_map({"amplitude", "omega", "phase"});
      sim::Sinusoid s;
      s.amplitude = scale * t.number("amplitude");
      s.omega = t.at("omega", "angular frequency in rad/s").non_negative();
      s.phase = t.number("phase", 0.0) + (std::string(kind) == "cos" ? M_PI / 2 : 0.0);
      r.terms.push_back(s);
    }
  }
  return r;
}

sim::Disturbance read_disturbance(const YamlNode& n, const Coords& c) {
  n.expect_map({"constant", "pulses"});
  sim::Disturbance d;
  d.constant = std::vector<double>(c.names.size(), 0.0);
  if (auto k = n.find("constant")) d.constant = read_coord_values(*k, c, 0.0);
  if (auto ps = n.find("pulses")) {
    for (const YamlNode& p : ps->items("pulses {coord, magnitude, from, to}")) {
      p.expect_map({"coord", "magnitude", "from", "to"});
      sim::Pulse pulse;
      const YamlNode coord = p.at("coord", "a coordinate name");
      pulse.coord = c.index(coord.string(), coord);
      pulse.magnitude = p.number("magnitude");
      pulse.t0 = p.at("from", "start time in s").non_negative();
      const YamlNode to = p.at("to", "end time in s");
      pulse.t1 = to.number();
      if (!(pulse.t1 > pulse.t0)) to.fail("expected an end time after 'from'");
      d.pulses.push_back(pulse);
    }
  }
  return d;
}

struct Initial {
  std::vector<double> q, qd;
};

Initial read_initial(const YamlNode& n, const Coords& c) {
  n.expect_map({"q", "qdot"});
  Initial s{std::vector<double>(c.names.size(), 0.0), std::vector<double>(c.names.size(), 0.0)};
  if (auto q = n.find("q")) s.q = read_coord_values(*q, c, 0.0);
  if (auto qd = n.find("qdot")) s.qd = read_coord_values(*qd, c, 0.0);
  return s;
}

template <class Plant>
void read_plants(const YamlNode& plant, sim::Problem& p) {
  p.truth = read_params<Plant>(plant.at("true", "the true plant's parameters"));
  p.nominal = read_params<Plant>(plant.at("nominal", "the controller's nominal parameters"));
}

sim::Problem read_problem(const YamlNode& root) {
  root.expect_map({"name", "description", "plant", "simulation", "disturbance", "initial", "cases",
                   "uncertainty", "objective", "constraints", "design", "optimizer"});
  sim::Problem p;
  p.source = root.file();
  p.name = root.at("name", "a problem name").string();

  const YamlNode plant = root.at("plant", "the plant: model, true, nominal");
  plant.expect_map({"model", "true", "nominal"});
  const std::string model = plant.at("model", "ppr or arm2").choice({"ppr", "arm2"});
  if (model == "ppr") read_plants<model::PprRobot>(plant, p);
  if (model == "arm2") read_plants<model::TwoLinkArm>(plant, p);
  const Coords coords{p.coordinates(), p.angular()};
  const size_t n = coords.names.size();

  const YamlNode sim = root.at("simulation", "step, horizon, ...");
  sim.expect_map({"step", "horizon", "mode", "settling_time", "divergence_bound"});
  p.settings.step = sim.at("step", "the RK4 step and sampling time in s").positive();
  const YamlNode horizon = sim.at("horizon", "the simulated time in s");
  const double ratio = horizon.positive() / p.settings.step;
  constexpr double kMaxSteps = 1e8;
  if (ratio > kMaxSteps)
    horizon.fail("expected at most 1e8 steps; horizon / step is " + std::to_string(ratio));
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    horizon.fail("expected a horizon that is a whole number of steps; " + horizon.string() +
                 " s is " + std::to_string(ratio) + " steps");
  p.settings.steps = static_cast<int>(std::round(ratio));
  if (auto m = sim.find("mode"))
    p.settings.mode = m->choice({"continuous", "sampled"}) == "sampled" ? sim::Mode::kSampled
                                                                       : sim::Mode::kContinuous;
  if (auto s = sim.find("settling_time")) {
    p.settings.settling_time = s->non_negative();
    if (p.settings.settling_time > p.settings.horizon())
      s->fail("settling_time is after the horizon; expected a time in [0, horizon]");
  }
  if (auto b = sim.find("divergence_bound")) p.settings.max_abs_state = b->positive();

  const auto default_dist = root.find("disturbance");
  const auto default_init = root.find("initial");
  const YamlNode cases = root.at("cases", "a list of cases");
  for (const YamlNode& c : cases.items("cases")) {
    c.expect_map({"name", "description", "reference", "disturbance", "initial", "gains", "dhat_0"});
    sim::Scenario s;
    const YamlNode name = c.at("name", "a case name");
    s.name = name.string();
    if (s.name.empty() || s.name.find_first_of("/\\ ") != std::string::npos)
      name.fail("expected a case name without spaces or slashes (it names a CSV file)");
    if (p.find_case(s.name) >= 0) name.fail("duplicate case name '" + s.name + "'");
    if (auto d = c.find("description")) s.description = d->string();
    const YamlNode ref = c.at("reference", "a reference per coordinate");
    ref.expect_map(coords.names);
    for (size_t i = 0; i < n; ++i)
      s.reference.push_back(read_reference(ref.at(coords.names[i], "its reference"), coords.angular[i]));
    const auto dist = c.has("disturbance") ? c.find("disturbance") : default_dist;
    s.disturbance.constant.assign(n, 0.0);
    if (dist) s.disturbance = read_disturbance(*dist, coords);
    const auto init = c.has("initial") ? c.find("initial") : default_init;
    Initial x0{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
    if (init) x0 = read_initial(*init, coords);
    s.q0 = x0.q;
    s.qd0 = x0.qd;
    s.dhat0.assign(n, 0.0);
    if (auto dh = c.find("dhat_0")) s.dhat0 = read_coord_values(*dh, coords, 0.0);
    const YamlNode gains = c.at("gains", "the SL design parameters");
    gains.expect_map(detail::design_names());
    s.design = detail::read_design(gains);
    p.cases.push_back(std::move(s));
  }
  if (p.cases.empty()) cases.fail("expected at least one case");
  return p;
}

// ---- Tuning sections ----

template <class Plant>
void read_ranges(const YamlNode& n, const sim::Problem& p, eval::Uncertainty& u) {
  std::vector<std::string> names;
  for (const auto& s : Plant::kParams) names.emplace_back(s.name);
  n.expect_map(names);
  const Plant& nominal = std::get<Plant>(p.nominal);
  for (const auto& [name, r] : n.entries()) {
    const int i = static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
    eval::ParamRange range{i, 0, 0};
    std::optional<YamlNode> low;  // the node that sets range.lo
    if (r.has("relative")) {
      r.expect_map({"relative"});
      low = r.at("relative", "");
      const double f = low->non_negative();
      range.lo = nominal.p[i] * (1 - f);
      range.hi = nominal.p[i] * (1 + f);
      if (range.lo > range.hi) std::swap(range.lo, range.hi);  // a negative nominal value
    } else {
      r.expect_map({"min", "max"});
      low = r.at("min", "the smallest value");
      range.lo = low->number();
      const YamlNode hi = r.at("max", "the largest value");
      range.hi = hi.number();
      if (!(range.hi >= range.lo)) hi.fail("expected max >= min");
    }
    const auto& spec = Plant::kParams[i];
    const std::string expected = outside_domain(spec, range.lo);
    if (!expected.empty())
      low->fail("the range of the " + name + " [" + std::string(spec.unit) + "] is [" +
                format_number(range.lo) + ", " + format_number(range.hi) + "]; expected " +
                expected + " for every plant in it");
    u.params.push_back(range);
  }
  // M(q) of both plants is positive definite in every configuration exactly when expressions
  // that grow with every parameter's magnitude are positive (ppr: J3 + m2 m3 l^2 / (m2 + m3);
  // arm2: I2 + m2 lc2^2 and det M at cos q2 = 1), so if any plant in the box is singular, so is
  // one of its corners, once a range that contains 0 is split there.
  std::vector<std::vector<double>> values;
  size_t corners = 1;
  for (const eval::ParamRange& r : u.params) {
    values.push_back({r.lo, r.hi});
    if (r.lo < 0 && r.hi > 0) values.back().push_back(0.0);
    corners *= values.back().size();
  }
  for (size_t c = 0; c < corners; ++c) {
    Plant plant = nominal;
    std::string with;
    for (size_t j = 0, rest = c; j < values.size(); rest /= values[j].size(), ++j) {
      const eval::ParamRange& r = u.params[j];
      plant.p[r.index] = values[j][rest % values[j].size()];
      with += (j ? ", " : "") + names[r.index] + " = " + format_number(plant.p[r.index]);
    }
    check_inertia(plant, n, "the plant with " + with + " (other parameters nominal) has",
                  "ranges in which every plant has");
  }
}

eval::SampleSetSpec read_sample_set(const YamlNode& n) {
  n.expect_map({"method", "count", "seed", "role"});
  eval::SampleSetSpec s;
  if (auto r = n.find("role")) s.scored = r->choice({"cost", "stability"}) == "cost";
  const std::string m = n.at("method", "sobol, latin_hypercube, uniform or corners")
                            .choice({"sobol", "latin_hypercube", "uniform", "corners"});
  s.method = m == "sobol"             ? eval::Sampling::kSobol
             : m == "latin_hypercube" ? eval::Sampling::kLatinHypercube
             : m == "uniform"         ? eval::Sampling::kUniform
                                      : eval::Sampling::kCorners;
  if (s.method != eval::Sampling::kCorners) {
    const YamlNode c = n.at("count", "the number of plants");
    const long count = c.integer();
    if (count < 1 || count > 100000) c.fail("expected a count from 1 to 100000");
    s.count = static_cast<int>(count);
  }
  if (auto seed = n.find("seed")) {
    const long v = seed->integer();
    if (v < 0) seed->fail("expected a seed >= 0");
    s.seed = static_cast<std::uint64_t>(v);
  }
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
  if (kind == "mean" && colon == std::string::npos) a.kind = eval::AggKind::kMean;
  else if (kind == "worst" && colon == std::string::npos) a.kind = eval::AggKind::kWorst;
  else if (kind == "cvar") a = {eval::AggKind::kCvar, param(0, 1, "BETA with 0 <= BETA < 1")};
  else if (kind == "mean_std") a = {eval::AggKind::kMeanStd, param(0, 1e9, "KAPPA with KAPPA >= 0")};
  else n.fail("unknown aggregation '" + t + "'; expected mean, worst, cvar:BETA or mean_std:KAPPA");
  return a;
}

std::vector<double> read_weights(const std::optional<YamlNode>& n, const std::vector<std::string>& names,
                                 double fallback) {
  std::vector<double> w(names.size(), fallback);
  if (!n) return w;
  n->expect_map(names);
  for (const auto& [k, v] : n->entries())
    w[std::find(names.begin(), names.end(), k) - names.begin()] = v.non_negative();
  return w;
}

void read_tuning(const YamlNode& root, tune::TuneProblem& tp) {
  const sim::Problem& p = tp.sim;
  const std::vector<std::string> coords = p.coordinates();
  std::vector<std::string> case_names;
  for (const auto& c : p.cases) case_names.push_back(c.name);

  auto& u = tp.eval.uncertainty;
  if (auto un = root.find("uncertainty")) {
    un->expect_map({"parameters", "disturbance_scale", "include", "training", "validation"});
    if (auto ps = un->find("parameters")) {
      if (std::holds_alternative<model::PprRobot>(p.truth)) read_ranges<model::PprRobot>(*ps, p, u);
      else read_ranges<model::TwoLinkArm>(*ps, p, u);
    }
    if (auto ds = un->find("disturbance_scale")) {
      ds->expect_map({"min", "max"});
      u.disturbance_lo = ds->at("min", "the smallest scale").non_negative();
      const YamlNode hi = ds->at("max", "the largest scale");
      u.disturbance_hi = hi.number();
      if (!(u.disturbance_hi >= u.disturbance_lo)) hi.fail("expected max >= min");
    }
    if (auto inc = un->find("include"))
      for (const YamlNode& i : inc->items("plants ('true' or 'nominal')")) {
        const std::string which = i.choice({"true", "nominal"});
        u.include.push_back(which == "true" ? p.truth : p.nominal);
        u.include_names.push_back(which);
      }
    auto sets = [](const YamlNode& n) {
      std::vector<eval::SampleSetSpec> out;
      if (!n.is_sequence()) return std::vector<eval::SampleSetSpec>{read_sample_set(n)};
      for (const YamlNode& i : n.items("sample sets {method, count, seed}")) out.push_back(read_sample_set(i));
      return out;
    };
    if (auto t = un->find("training")) u.training = sets(*t);
    if (auto v = un->find("validation")) u.validation = sets(*v);
  }

  auto& obj = tp.eval.objective;
  obj.error_weight.assign(coords.size(), 1.0);
  obj.effort_weight.assign(coords.size(), 0.0);
  obj.case_weight.assign(p.cases.size(), 1.0);
  obj.modes = {p.settings.mode};
  if (auto on = root.find("objective")) {
    on->expect_map({"modes", "error_weights", "effort_weights", "case_weights", "aggregate",
                    "divergence_penalty", "normalise", "combine"});
    if (auto nz = on->find("normalise"))
      obj.normalise_by_reference = nz->choice({"reference", "problem_gains"}) == "problem_gains";
    if (auto cb = on->find("combine")) {
      const std::string c = cb->choice({"mean", "worst", "dominance"});
      obj.worst_case = c != "mean";
      obj.dominance = c == "dominance";
      if (obj.dominance && !obj.normalise_by_reference)
        cb->fail("'dominance' scores costs against the problem's own gains; expected normalise: "
                 "problem_gains");
    }
    if (auto ms = on->find("modes")) {
      obj.modes.clear();
      for (const YamlNode& m : ms->items("modes")) {
        const sim::Mode mode = m.choice({"continuous", "sampled"}) == "sampled"
                                   ? sim::Mode::kSampled
                                   : sim::Mode::kContinuous;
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
  }

  auto& con = tp.eval.constraints;
  if (auto cn = root.find("constraints")) {
    cn->expect_map({"condition21_margin", "condition21_along_run", "peak_u", "peak_u_relative",
                    "peak_u_relative_to", "no_divergence"});
    if (auto m = cn->find("condition21_margin")) con.condition21_margin = m->non_negative();
    if (auto a = cn->find("condition21_along_run")) con.condition21_along_run = a->choice({"true", "false"}) == "true";
    if (auto pu = cn->find("peak_u")) con.peak_u = read_weights(pu, coords, 0.0);
    if (auto r = cn->find("peak_u_relative")) con.peak_u_relative = r->positive();
    if (auto r = cn->find("peak_u_relative_to"))
      con.peak_u_per_plant = r->choice({"set", "plant"}) == "plant";
    if (auto nd = cn->find("no_divergence")) con.no_divergence = nd->choice({"true", "false"}) == "true";
  }

  auto& space = tp.space;
  if (auto dn = root.find("design")) {
    std::vector<std::string> keys = detail::design_names();
    keys.push_back("start");
    dn->expect_map(keys);
    for (int k = 0; k < tune::DesignSpace::kSize; ++k) {
      const std::string name(control::Design<double>::kNames[k]);
      const YamlNode v = dn->at(name, "{min, max[, scale]} or {fixed: value}");
      auto& ps = space.p[k];
      if (v.has("fixed")) {
        v.expect_map({"fixed"});
        ps.fixed = true;
        const YamlNode fv = v.at("fixed", "");
        ps.value = name.rfind("alpha", 0) == 0 ? fv.non_negative() : fv.positive();
        space.start[k] = ps.value;
        continue;
      }
      v.expect_map({"min", "max", "scale"});
      ps.lo = v.number("min");
      const YamlNode hi = v.at("max", "the upper bound");
      ps.hi = hi.number();
      if (!(ps.hi >= ps.lo)) hi.fail("expected max >= min");
      if (auto sc = v.find("scale")) ps.log = sc->choice({"log", "linear"}) == "log";
      const bool rate = name.rfind("alpha", 0) == 0;
      if (ps.log && !(ps.lo > 0)) v.fail("a log-scaled parameter needs min > 0");
      if (!(rate ? ps.lo >= 0 : ps.lo > 0))
        v.fail(std::string("expected ") + (rate ? "min >= 0 for a learning rate" : "min > 0 for a gain"));
    }
    if (auto st = dn->find("start")) {
      st->expect_map(detail::design_names());
      space.start = detail::read_design(*st);
      for (int k = 0; k < tune::DesignSpace::kSize; ++k)
        if (space.p[k].fixed) space.start[k] = space.p[k].value;  // fixed values win
      space.start_given = true;
      if (!space.contains(space.start)) st->fail("the start point is outside the design bounds");
    }
    const double best = space.max_condition21_margin();
    if (!(best > con.condition21_margin))
      dn->fail("the design bounds exclude condition (21): the largest margin any design in them "
               "reaches is " + format_number(best) + ", constraints.condition21_margin asks for more than " +
               format_number(con.condition21_margin));
  }

  if (auto on = root.find("optimizer")) {
    on->expect_map({"stages", "max_evals", "time_limit", "xtol_rel", "ftol_rel", "multistart",
                    "seed", "threads", "per_case"});
    auto& o = tp.options;
    if (auto st = on->find("stages")) {
      o.stages.clear();
      for (const YamlNode& s : st->items("optimiser stages")) {
        const std::string name = s.string();
        if (const std::string why = tune::stage_problem(name); !why.empty()) s.fail(why);
        if (name == "ceres" && !obj.aggregation.is_sum_of_squares())
          s.fail("Ceres minimises sums of squares and supports only objective.aggregate: mean, not " +
                 obj.aggregation.text());
        o.stages.push_back(name);
      }
      if (o.stages.empty()) st->fail("expected at least one stage");
    }
    auto count = [&](const char* key, int& out, long lo) {
      if (auto v = on->find(key)) {
        const long x = v->integer();
        if (x < lo || x > 100000000) v->fail("expected a whole number >= " + std::to_string(lo));
        out = static_cast<int>(x);
      }
    };
    count("max_evals", o.max_evals, 1);
    count("multistart", o.multistart, 1);
    count("threads", o.threads, 0);
    if (auto v = on->find("time_limit")) o.time_limit = v->non_negative();
    if (auto v = on->find("xtol_rel")) o.xtol_rel = v->non_negative();
    if (auto v = on->find("ftol_rel")) o.ftol_rel = v->non_negative();
    if (auto v = on->find("seed")) {
      const long x = v->integer();
      if (x < 0) v->fail("expected a seed >= 0");
      o.seed = static_cast<std::uint64_t>(x);
    }
    if (auto v = on->find("per_case")) o.per_case = v->choice({"true", "false"}) == "true";
  }
}

tune::TuneProblem read_tune_problem(const YamlNode& root) {
  tune::TuneProblem tp;
  tp.sim = read_problem(root);
  read_tuning(root, tp);
  return tp;
}

}  // namespace

tune::TuneProblem load_tune_problem(const std::string& path) {
  return read_tune_problem(load_yaml_file(path));
}

tune::TuneProblem load_tune_problem_text(const std::string& text, const std::string& name) {
  return read_tune_problem(load_yaml_text(text, name));
}

sim::Problem load_problem(const std::string& path) { return load_tune_problem(path).sim; }

std::vector<const sim::Scenario*> select_cases(const sim::Problem& problem,
                                               const std::vector<std::string>& names,
                                               const std::string& where) {
  const std::string& blame = where.empty() ? problem.source : where;
  std::vector<const sim::Scenario*> out;
  std::vector<std::string> known;
  for (const auto& s : problem.cases) known.push_back(s.name);
  for (const auto& name : names) {
    const int i = problem.find_case(name);
    if (std::find(names.begin(), names.end(), name) != names.begin() + (&name - names.data()))
      throw ConfigError(blame, "case '" + name + "' is named twice; name each case once");
    if (i < 0) {
      std::string all;
      for (const auto& k : known) all += (all.empty() ? "" : ", ") + k;
      throw ConfigError(blame, "no case '" + name + "'" + suggestion(name, known) +
                                   "; expected one of " + all);
    }
    out.push_back(&problem.cases[i]);
  }
  if (names.empty())
    for (const auto& s : problem.cases) out.push_back(&s);
  return out;
}

sim::Problem load_problem_text(const std::string& text, const std::string& name) {
  return load_tune_problem_text(text, name).sim;
}

}  // namespace sltune::io

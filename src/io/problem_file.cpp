#include "sltune/io/problem_file.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "design_yaml.hpp"
#include "sltune/error.hpp"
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
    if (spec.domain == Domain::kPositive && !(x > 0))
      v.fail("expected a positive value for " + what + ", got " + v.string());
    if (spec.domain == Domain::kNonNegative && !(x >= 0))
      v.fail("expected a value >= 0 for " + what + ", got " + v.string());
    plant.p[i] = x;
  }
  const double lowest = model::min_inertia_eigenvalue(plant);
  if (!(lowest > 1e-12)) {
    std::ostringstream s;
    s << "these parameters give an inertia matrix M(q) that is not positive definite (smallest "
         "eigenvalue "
      << lowest << "); expected physical parameters with M(q) > 0 in every configuration";
    n.fail(s.str());
  }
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
  root.expect_map({"name", "description", "plant", "simulation", "disturbance", "initial", "cases"});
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

}  // namespace

sim::Problem load_problem(const std::string& path) { return read_problem(load_yaml_file(path)); }

std::vector<const sim::Scenario*> select_cases(const sim::Problem& problem,
                                               const std::vector<std::string>& names) {
  std::vector<const sim::Scenario*> out;
  std::vector<std::string> known;
  for (const auto& s : problem.cases) known.push_back(s.name);
  for (const auto& name : names) {
    const int i = problem.find_case(name);
    if (std::find(names.begin(), names.end(), name) != names.begin() + (&name - names.data()))
      throw ConfigError(problem.source, "case '" + name + "' is named twice; name each case once");
    if (i < 0) {
      std::string all;
      for (const auto& k : known) all += (all.empty() ? "" : ", ") + k;
      throw ConfigError(problem.source, "no case '" + name + "'" + suggestion(name, known) +
                                            "; expected one of " + all);
    }
    out.push_back(&problem.cases[i]);
  }
  if (names.empty())
    for (const auto& s : problem.cases) out.push_back(&s);
  return out;
}

sim::Problem load_problem_text(const std::string& text, const std::string& name) {
  return read_problem(load_yaml_text(text, name));
}

}  // namespace sltune::io

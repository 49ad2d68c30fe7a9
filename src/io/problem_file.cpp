#include "sltune/io/problem_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <tuple>
#include <utility>

#include "design_yaml.hpp"
#include "problem_yaml.hpp"
#include "sltune/error.hpp"
#include "sltune/io/mjcf_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/urdf_file.hpp"
#include "sltune/sim/substeps.hpp"
#include "task_reference.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

using detail::check_inertia;
using detail::outside_domain;

struct Coords {
  std::vector<std::string> names;
  std::vector<bool> angular;

  int index(const std::string& name, const YamlNode& where) const {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<int>(i);
    where.fail("unknown coordinate '" + name + "'" + suggestion(name, names) +
               "; this plant's coordinates are " + detail::join(names));
  }
};

/// Sets the parameters `n` names (all of them when `all`) in `plant`, each checked against its
/// domain, then checks M(q) > 0 where the domains alone do not promise it.
template <class Plant>
void read_params(const YamlNode& n, Plant& plant, bool all) {
  std::vector<std::string> names;
  for (const auto& s : plant.params()) names.emplace_back(s.name);
  n.expect_map(names);
  for (size_t i = 0; i < names.size(); ++i) {
    const auto& spec = plant.params()[i];
    const std::string what = "the " + names[i] + " [" + std::string(spec.unit) + "]";
    const auto v = all ? std::optional(n.at(names[i], what.c_str())) : n.find(names[i]);
    if (!v) continue;
    const double x = v->number();
    const std::string expected = outside_domain(spec, x);
    if (!expected.empty())
      v->fail("expected " + expected + " for " + what + ", got " + v->string());
    plant.p[i] = x;
  }
  if constexpr (Plant::kInertiaCheck == model::InertiaCheck::kCorners)
    check_inertia(plant, n, "these parameters give", "physical parameters with");
}

/// Per-coordinate values {coord: number}; coordinates not named get `fallback`.
std::vector<double> read_coord_values(const YamlNode& n, const Coords& c, double fallback) {
  if (!n.is_map()) n.fail("expected a mapping from coordinate name to number");
  std::vector<double> v(c.names.size(), fallback);
  n.expect_map(c.names);
  for (const auto& [k, val] : n.entries()) v[c.index(k, val)] = val.number();
  return v;
}

/// One value >= 0 for every coordinate, or {coord: value} (others 0): `what` names the unit.
std::vector<double> read_per_coord(const YamlNode& n, const Coords& c, const std::string& what) {
  std::vector<double> v(c.names.size(), n.is_map() ? 0.0 : n.non_negative());
  if (n.is_map()) {
    v = read_coord_values(n, c, 0.0);
    for (const auto& [k, val] : n.entries())
      if (!(val.number() >= 0)) val.fail("expected " + what + " >= 0, got " + val.string());
  }
  return v;
}

/// plant.elastic: the stiffness and transmission damping of every joint, into the parameters
/// `p` of a plant of `model` (UrdfModel::elastic_index).
void read_elastic(const YamlNode& n, const model::UrdfModel& model, std::vector<double>& p) {
  n.expect_map(detail::keys("plant.elastic"));
  std::vector<bool> angular;
  for (const auto& b : model.bodies) angular.push_back(!b.prismatic);
  const Coords c{model.joints, angular};
  const YamlNode k =
      n.at("stiffness", "the joints' stiffness in N m/rad (one value or {joint: value})");
  const std::vector<double> K = read_per_coord(k, c, "a stiffness in N m/rad");
  const std::vector<double> D =
      n.has("transmission_damping")
          ? read_per_coord(n.at("transmission_damping", ""), c, "a damping in N m s/rad")
          : std::vector<double>(c.names.size(), 0.0);
  for (int i = 0; i < model.dof(); ++i) {
    if (!(K[i] > 0))
      k.fail("expected a stiffness > 0 for joint '" + model.joints[i] +
             "' (every joint is elastic)");
    p[model.elastic_index() + 2 * i] = K[i];
    p[model.elastic_index() + 2 * i + 1] = D[i];
  }
}

/// The real arm's loop (sim::RealLoop): the sections timing, sensing and drive of `root`.
sim::RealLoop read_loop(const YamlNode& root, const Coords& c, const sim::Problem& p) {
  sim::RealLoop loop;
  if (auto t = root.find("timing")) {
    t->expect_map(detail::keys("timing"));
    if (auto d = t->find("delay")) {
      const long n = d->integer();
      if (n < 0 || n > control::kMaxDelay)
        d->fail("expected a delay of 0 to " + std::to_string(control::kMaxDelay) +
                " whole samples, got " + d->string());
      loop.delay = static_cast<int>(n);
    }
  }
  if (auto s = root.find("sensing")) {
    s->expect_map(detail::keys("sensing"));
    if (auto q = s->find("position")) {
      q->expect_map(detail::keys("sensing.position"));
      if (auto r = q->find("resolution"))
        loop.position_resolution = read_per_coord(*r, c, "a resolution");
      if (auto w = q->find("noise"))
        loop.position_noise = read_per_coord(*w, c, "a standard deviation");
    }
    if (auto v = s->find("velocity")) {
      v->expect_map(detail::keys("sensing.velocity"));
      const YamlNode from = v->at("from", "measured or difference");
      loop.differenced = from.choice({"measured", "difference"}) == "difference";
      if (auto w = v->find("noise")) {
        if (loop.differenced)
          w->fail(
              "a differenced velocity has the position's noise and resolution; noise is for "
              "from: measured");
        loop.velocity_noise = read_per_coord(*w, c, "a standard deviation");
      }
      if (auto f = v->find("cutoff")) {
        if (!loop.differenced) f->fail("cutoff filters a differenced velocity (from: difference)");
        loop.velocity_cutoff = f->positive();
      }
    }
    if (auto seed = s->find("seed")) {
      const long n = seed->integer();
      if (n < 0) seed->fail("expected a seed >= 0");
      loop.seed = static_cast<std::uint64_t>(n);
    }
  }
  if (auto d = root.find("drive")) {
    d->expect_map(detail::keys("drive"));
    if (auto l = d->find("lag")) loop.lag = l->positive();
    if (auto r = d->find("rate_limit")) {
      loop.rate_limit = read_per_coord(*r, c, "a rate limit in N m/s");
    }
    if (auto s = d->find("saturation")) {
      if (!s->is_map() && s->string() == "urdf") {
        std::visit(
            [&](const auto& plant) {
              if constexpr (requires { plant.model->limits; })
                for (const auto& lim : plant.model->limits) loop.saturation.push_back(lim.effort);
              else
                s->fail(
                    "saturation: urdf needs a plant read from a URDF or MJCF; give the limits in "
                    "N m instead");
            },
            p.truth);
      } else {
        loop.saturation = read_per_coord(*s, c, "a torque limit in N m");
      }
    }
  }
  return loop;
}

sim::CoordReference read_reference(const YamlNode& n, bool angular) {
  n.expect_map(detail::keys("reference (a coordinate's)"));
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
      t.expect_map(detail::keys("reference sin and cos terms"));
      sim::Sinusoid s;
      s.amplitude = scale * t.number("amplitude");
      s.omega = t.at("omega", "angular frequency in rad/s").non_negative();
      s.phase = t.number("phase", 0.0) + (std::string(kind) == "cos" ? M_PI / 2 : 0.0);
      r.terms.push_back(s);
    }
  }
  return r;
}

Vec<double, 3> read_vector3(const YamlNode& n, const char* what);

/// A push's or pulse's `from` and `to`.
void read_interval(const YamlNode& n, double& t0, double& t1) {
  t0 = n.at("from", "start time in s").non_negative();
  const YamlNode to = n.at("to", "end time in s");
  t1 = to.number();
  if (!(t1 > t0)) to.fail("expected an end time after 'from'");
}

/// `pushes: [{link, force, moment, frame, from, to}]`: wrenches on links of a URDF plant.
sim::LinkPush read_push(const YamlNode& w, const sim::Problem& p) {
  w.expect_map(detail::keys("disturbance.pushes"));
  sim::LinkPush push;
  const YamlNode link = w.at("link", "a link of the URDF");
  push.link = link.string();
  std::visit(
      [&](const auto& plant) {
        if constexpr (requires { plant.model->frames; }) {
          const auto& frames = plant.model->frames;
          const auto at = frames.find(push.link);
          std::vector<std::string> links;
          for (const auto& [name, frame] : frames) links.push_back(name);
          if (at == frames.end())
            link.fail("no link '" + push.link + "' in " + plant.model->file +
                      suggestion(push.link, links) + "; its links: " + detail::join(links, ", "));
          if (at->second.body < 0)
            link.fail("link '" + push.link + "' is fixed to the base; expected a link that moves");
          push.frame = at->second;
        } else {
          link.fail(
              "pushes on links need a plant read from a URDF or MJCF (plant.model: urdf or "
              "mjcf); a "
              "pulse with `torque` pushes a coordinate");
        }
      },
      p.truth);
  if (!w.has("force") && !w.has("moment"))
    w.fail("expected a force [N] or a moment [N m] (or both)");
  if (auto f = w.find("force")) push.force = read_vector3(*f, "[x, y, z] in N");
  if (auto m = w.find("moment")) push.moment = read_vector3(*m, "[x, y, z] in N m");
  if (auto f = w.find("frame")) push.world = f->choice({"link", "world"}) == "world";
  read_interval(w, push.t0, push.t1);
  return push;
}

sim::Disturbance read_disturbance(const YamlNode& n, const Coords& c, const sim::Problem& problem) {
  n.expect_map(detail::keys("disturbance"));
  sim::Disturbance d;
  d.constant = std::vector<double>(c.names.size(), 0.0);
  if (auto k = n.find("constant")) d.constant = read_coord_values(*k, c, 0.0);
  if (auto ps = n.find("pulses")) {
    for (const YamlNode& p : ps->items("pulses {coord, magnitude or torque, from, to}")) {
      p.expect_map(detail::keys("disturbance.pulses"));
      sim::Pulse pulse;
      const YamlNode coord = p.at("coord", "a coordinate name");
      pulse.coord = c.index(coord.string(), coord);
      pulse.torque = p.has("torque");
      if (pulse.torque == p.has("magnitude"))
        p.fail(
            "expected one of magnitude (an acceleration, m/s^2 or rad/s^2) and torque (N m, or "
            "N on a prismatic joint)");
      pulse.magnitude = p.number(pulse.torque ? "torque" : "magnitude");
      read_interval(p, pulse.t0, pulse.t1);
      d.pulses.push_back(pulse);
    }
  }
  if (auto ws = n.find("pushes"))
    for (const YamlNode& w : ws->items("pushes {link, force, moment, frame, from, to}"))
      d.pushes.push_back(read_push(w, problem));
  return d;
}

struct Initial {
  std::vector<double> q, qd;
};

Initial read_initial(const YamlNode& n, const Coords& c) {
  n.expect_map(detail::keys("initial"));
  Initial s{std::vector<double>(c.names.size(), 0.0), std::vector<double>(c.names.size(), 0.0)};
  if (auto q = n.find("q")) s.q = read_coord_values(*q, c, 0.0);
  if (auto qd = n.find("qdot")) s.qd = read_coord_values(*qd, c, 0.0);
  return s;
}

template <class Plant>
void read_plants(const YamlNode& plant, sim::Problem& p) {
  plant.expect_map(detail::keys("plant"));
  Plant truth, nominal;
  read_params(plant.at("true", "the true plant's parameters"), truth, true);
  read_params(plant.at("nominal", "the controller's nominal parameters"), nominal, true);
  p.truth = truth;
  p.nominal = nominal;
}

Vec<double, 3> read_vector3(const YamlNode& n, const char* what) {
  const std::vector<YamlNode> items = n.items(what);
  if (items.size() != 3) n.fail(std::string("expected ") + what);
  return {items[0].number(), items[1].number(), items[2].number()};
}

/// `model: urdf` (or `mjcf`): the tree from `file` (relative to the problem file), its file's
/// values the nominal model unless `nominal` overrides some, and the true plant the nominal one
/// unless `true` does.
void read_urdf_plants(const YamlNode& plant, sim::Problem& p, bool mjcf) {
  plant.expect_map(detail::keys("plant (urdf)"));
  UrdfSettings set;
  const char* kind = mjcf ? "MJCF" : "URDF";
  const YamlNode file = plant.at(
      "file", (std::string("the ") + kind + " file, relative to the problem file").c_str());
  std::filesystem::path path = file.string();
  if (path.is_relative()) path = std::filesystem::path(plant.file()).parent_path() / path;
  if (!std::filesystem::is_regular_file(path))
    file.fail(std::string("no ") + kind + " file " + path.string() +
              (std::filesystem::path(file.string()).is_relative()
                   ? " (a relative path is taken from the problem file's folder)"
                   : ""));
  if (auto g = plant.find("gravity")) set.gravity = read_vector3(*g, "[x, y, z] in m/s^2");
  if (auto pl = plant.find("payload")) {
    pl->expect_map(detail::keys("plant.payload"));
    set.payload_link = pl->at("link", "the name of the link that carries it").string();
    set.payload_mass = pl->number("mass", 0.0);
    if (set.payload_mass < 0) pl->at("mass", "").fail("expected a payload mass >= 0");
    if (auto c = pl->find("com")) set.payload_com = read_vector3(*c, "[x, y, z] in m");
  }
  if (auto gr = plant.find("grasp")) {
    gr->expect_map(detail::keys("plant.grasp"));
    set.grasp_link = gr->at("link", "the name of the link that holds the part").string();
    const YamlNode mass = gr->at("mass", "the part's mass in kg");
    set.grasp_mass = mass.non_negative();
    if (auto c = gr->find("com")) set.grasp_com = read_vector3(*c, "[x, y, z] in m");
  }
  if (auto v = plant.find("coulomb_velocity")) set.coulomb_velocity = v->positive();
  const auto elastic = plant.find("elastic");
  set.elastic = elastic.has_value();
  std::shared_ptr<const model::UrdfModel> model;
  try {
    model = mjcf ? load_mjcf(path.string(), set) : load_urdf(path.string(), set);
  } catch (const UnknownPayloadLink& e) {  // at the problem file's key, with the URDF's links
    const std::string& link = e.key == "grasp" ? set.grasp_link : set.payload_link;
    plant.at(e.key, "")
        .at("link", "")
        .fail("no link '" + link + "' in " + path.filename().string() +
              "; its links: " + detail::join(e.links, ", ") + suggestion(link, e.links));
  }
  auto read = [&]<int N>(std::integral_constant<int, N>) {
    if (model->dof() != N) return;
    model::UrdfRobotT<N> nominal{model, model->nominal};
    if (elastic) read_elastic(*elastic, *model, nominal.p);
    if (auto n = plant.find("nominal")) read_params(*n, nominal, false);
    model::UrdfRobotT<N> truth = nominal;
    if (auto t = plant.find("true")) read_params(*t, truth, false);
    for (int i = 0; elastic && i < N; ++i)
      if (!(truth.armature(i) > 0))
        elastic->fail("joint '" + model->joints[i] + "' has no motor inertia (joints." +
                      model->joints[i] +
                      ".armature is 0); an elastic joint's motor side needs one: set it in the "
                      "URDF (<drake:rotor_inertia>), the MJCF (armature) or in plant.true");
    p.truth = truth;
    p.nominal = nominal;
  };
  [&]<int... N>(std::integer_sequence<int, N...>) {
    (read(std::integral_constant<int, N + 1>{}), ...);
  }
  (std::make_integer_sequence<int, model::kUrdfJoints>{});
}

sim::SimSettings read_settings(const YamlNode& sim) {
  sim.expect_map(detail::keys("simulation"));
  sim::SimSettings set;
  set.step = sim.at("step", "the RK4 step and sampling time in s").positive();
  const YamlNode horizon = sim.at("horizon", "the simulated time in s");
  const double ratio = horizon.positive() / set.step;
  constexpr double kMaxSteps = 1e8;
  if (ratio > kMaxSteps)
    horizon.fail("expected at most 1e8 steps; horizon / step is " + std::to_string(ratio));
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    horizon.fail("expected a horizon that is a whole number of steps; " + horizon.string() +
                 " s is " + std::to_string(ratio) + " steps");
  set.steps = static_cast<int>(std::round(ratio));
  if (auto m = sim.find("mode"))
    set.mode = m->choice({"continuous", "sampled"}) == "sampled" ? sim::Mode::kSampled
                                                                 : sim::Mode::kContinuous;
  if (auto s = sim.find("settling_time")) {
    set.settling_time = s->non_negative();
    if (set.settling_time > set.horizon())
      s->fail("settling_time is after the horizon; expected a time in [0, horizon]");
  }
  if (auto b = sim.find("divergence_bound")) set.max_abs_state = b->positive();
  set.substeps = 0;  // auto
  if (auto n = sim.find("substeps"); n && n->string() != "auto") {
    char* end = nullptr;
    const std::string text = n->string();
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(v >= 1 && v <= 1000 && v == std::round(v)))
      n->fail("expected auto or a whole number of RK4 steps per sample in [1, 1000], got '" + text +
              "'");
    set.substeps = static_cast<int>(v);
    if (static_cast<double>(set.steps) * set.substeps > kMaxSteps)
      n->fail("expected at most 1e8 RK4 steps in all; horizon / step x substeps is " +
              format_number(static_cast<double>(set.steps) * set.substeps));
  }
  return set;
}

/// Where a fixed simulation.substeps is too few for RK4 to stay stable on the true plant: the
/// warning for the case and mode that need the most, or "".
std::string substeps_warning(const sim::Problem& p) {
  sim::Stiffness worst;
  int need = p.settings.substeps;
  const sim::Scenario* where = nullptr;
  sim::Mode mode = sim::Mode::kContinuous;
  const sim::Mode other =
      p.settings.mode == sim::Mode::kSampled ? sim::Mode::kContinuous : sim::Mode::kSampled;
  for (const sim::Scenario& c : p.cases)
    for (const sim::Mode m : {p.settings.mode, other}) {  // the problem's own mode first
      const sim::Stiffness s = sim::stiffness(p.truth, c, p.settings, m);
      const int n = sim::substeps_for(s.rate, p.settings.step);
      if (n > need) std::tie(worst, need, where, mode) = std::tuple(s, n, &c, m);
    }
  if (where == nullptr) return "";
  const std::string on = worst.coord < 0 ? "the closed loop's gains k1, k2 (every coordinate)"
                                         : "'" + p.coordinates()[worst.coord] + "'";
  return std::to_string(p.settings.substeps) + " RK4 steps per sample are too few for case '" +
         where->name + "' (" + std::string(sim::to_string(mode)) + "): a mode at " +
         detail::short_number(worst.rate) + " /s on " + on +
         " needs h lambda <= " + format_number(sim::kStableRate) +
         " per step; substeps: " + std::to_string(need) + " (or auto) keeps RK4 stable";
}

/// A case of `p` (whose cases so far it must not repeat); `default_dist` and `default_init`
/// stand where the case gives no disturbance or initial state.
sim::Scenario read_case(const YamlNode& c, sim::Problem& p, const Coords& coords,
                        const std::optional<YamlNode>& default_dist,
                        const std::optional<YamlNode>& default_init) {
  c.expect_map(detail::keys("cases"));
  const size_t n = coords.names.size();
  sim::Scenario s;
  const YamlNode name = c.at("name", "a case name");
  s.name = name.string();
  if (s.name.empty() || s.name.find_first_of("/\\ ") != std::string::npos)
    name.fail("expected a case name without spaces or slashes (it names a CSV file)");
  if (p.find_case(s.name) >= 0) name.fail("duplicate case name '" + s.name + "'");
  if (auto d = c.find("description")) s.description = d->string();
  const YamlNode ref = c.at("reference", "a reference per coordinate, waypoints or a file");
  if (detail::is_task_reference(ref)) {
    std::string file;
    s.reference = detail::read_task_reference(ref, coords.names, p.settings.horizon(), file);
    if (!file.empty()) p.reference_files.push_back(file);
  } else {
    ref.expect_map(coords.names);
    for (size_t i = 0; i < n; ++i)
      s.reference.push_back(
          read_reference(ref.at(coords.names[i], "its reference"), coords.angular[i]));
  }
  const auto dist = c.has("disturbance") ? c.find("disturbance") : default_dist;
  s.disturbance.constant.assign(n, 0.0);
  if (dist) s.disturbance = read_disturbance(*dist, coords, p);
  const auto init = c.has("initial") ? c.find("initial") : default_init;
  Initial x0{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  if (init) x0 = read_initial(*init, coords);
  s.q0 = x0.q;
  s.qd0 = x0.qd;
  s.dhat0.assign(n, 0.0);
  if (auto dh = c.find("dhat_0")) s.dhat0 = read_coord_values(*dh, coords, 0.0);
  if (auto g = c.find("grasp")) {
    g->expect_map(detail::keys("cases.grasp"));
    const bool part = std::visit(
        [](const auto& t) {
          if constexpr (requires { t.model->grasp; }) return t.model->grasp.body >= 0;
          return false;
        },
        p.truth);
    if (!part) g->fail("the plant has no part to grasp; expected plant.grasp: {link, mass, com}");
    s.grasp.from = g->at("from", "the time the hand closes, in s").non_negative();
    if (auto to = g->find("to")) {
      s.grasp.to = to->number();
      if (!(s.grasp.to > s.grasp.from)) to->fail("expected a release time after 'from'");
    }
  }
  const YamlNode gains = c.at("gains", "the SL design parameters");
  gains.expect_map(detail::design_names());
  s.design = detail::read_design(gains);
  return s;
}

}  // namespace

sim::Problem detail::read_problem(const YamlNode& root) {
  root.expect_map(detail::keys(""));
  sim::Problem p;
  p.source = root.file();
  p.name = root.at("name", "a problem name").string();

  const YamlNode plant = root.at("plant", "the plant: model, true, nominal");
#define SLTUNE_PLANT_NAME(P) std::string(model::P::kName),
  std::vector<std::string> models{SLTUNE_PLANTS(SLTUNE_PLANT_NAME)};
  models.erase(std::unique(models.begin(), models.end()), models.end());  // urdf: one name
  models.emplace_back("mjcf");  // the urdf plant, its tree read from MJCF
  const std::string name = plant.at("model", detail::join(models, " or ").c_str()).choice(models);
#define SLTUNE_READ_PLANTS(P)                                            \
  if constexpr (model::P::kName != model::UrdfRobot1::kName) /* below */ \
    if (name == model::P::kName) read_plants<model::P>(plant, p);
  SLTUNE_PLANTS(SLTUNE_READ_PLANTS)
#undef SLTUNE_PLANT_NAME
#undef SLTUNE_READ_PLANTS
  if (name == model::UrdfRobot1::kName || name == "mjcf")
    read_urdf_plants(plant, p, name == "mjcf");
  const Coords coords{p.coordinates(), p.angular()};

  p.settings = read_settings(root.at("simulation", "step, horizon, ..."));
  p.settings.loop = read_loop(root, coords, p);
  p.settings.loop.elastic = std::visit(
      [](const auto& t) {
        if constexpr (requires { t.elastic(); }) return t.elastic();
        return false;
      },
      p.truth);

  const auto default_dist = root.find("disturbance");
  const auto default_init = root.find("initial");
  const YamlNode cases = root.at("cases", "a list of cases");
  for (const YamlNode& c : cases.items("cases"))
    p.cases.push_back(read_case(c, p, coords, default_dist, default_init));
  if (p.cases.empty()) cases.fail("expected at least one case");
  if (auto n = root.at("simulation", "").find("substeps"); n && p.settings.substeps > 0)
    if (std::string w = substeps_warning(p); !w.empty())
      p.warnings.push_back(n->position() + ": warning: simulation.substeps: " + w);
  return p;
}

sim::Problem load_problem(const std::string& path) { return load_tune_problem(path).sim; }

sim::Problem load_problem_text(const std::string& text, const std::string& name) {
  return load_tune_problem_text(text, name).sim;
}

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
    if (i < 0)
      throw ConfigError(blame, "no case '" + name + "'" + suggestion(name, known) +
                                   "; expected one of " + detail::join(known));
    out.push_back(&problem.cases[i]);
  }
  if (names.empty())
    for (const auto& s : problem.cases) out.push_back(&s);
  return out;
}

}  // namespace sltune::io

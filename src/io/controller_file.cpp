#include "sltune/io/controller_file.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <sstream>
#include <utility>

#include "problem_yaml.hpp"
#include "sha256.hpp"
#include "sltune/error.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/mjcf_file.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/urdf_file.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kNominal = "nominal.";
constexpr const char* kTunedBy =
    "; expected a gain file of a URDF problem as `sltune tune` writes it";

/// The `count` numbers of a metadata value (written as text: "0.01", "0 0 -9.81").
std::vector<double> numbers(const YamlNode& v, size_t count) {
  std::istringstream words(v.string());
  std::vector<double> out;
  bool ok = true;
  for (std::string w; words >> w;) {
    double x = 0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), x);
    ok = ok && ec == std::errc() && end == w.data() + w.size() && std::isfinite(x);
    out.push_back(x);
  }
  if (!ok || out.size() != count)
    v.fail("expected " + std::to_string(count) + " finite number" + (count > 1 ? "s" : "") +
           ", got '" + v.string() + "'");
  return out;
}

/// The sltune.* mapping of a gain file that load_gains has read, with positions.
YamlNode recorded(const std::string& path) {
  const YamlNode root = load_yaml_file(path);
  const YamlNode params = root.entries().front().second.at("ros__parameters", "");
  return params.at("sltune", ("the deployment metadata (sltune.sample_time, sltune.urdf, ...)" +
                              std::string(kTunedBy))
                                 .c_str());
}

/// `p`, or relative to the folder of `base` when relative.
std::string beside(const std::string& p, const std::string& base) {
  const fs::path path(p);
  return path.is_relative() ? (fs::path(base).parent_path() / path).string() : p;
}

/// The design of `case_name` in `g` (empty: its only one), among the cases the file records.
const control::Design<double>& design_for(const GainSet& g, const std::string& case_name,
                                          const YamlNode& meta, const std::string& file) {
  std::vector<std::string> known;
  if (auto names = meta.find("case_names")) {
    std::istringstream words(names->string());
    for (std::string w; words >> w;) known.push_back(w);
  } else {
    for (const auto& [name, d] : g.per_case) known.push_back(name);
  }
  if (case_name.empty()) {
    if (g.all) return *g.all;
    if (g.per_case.size() == 1) return g.per_case.begin()->second;
    throw ConfigError(
        file, "gains for cases " + detail::join(known) + ": name the case the controller is for");
  }
  const control::Design<double>* d = g.for_case(case_name);
  const bool listed = std::find(known.begin(), known.end(), case_name) != known.end();
  if (d == nullptr || (!listed && !known.empty()))
    throw ConfigError(file, "no case '" + case_name + "'" + suggestion(case_name, known) +
                                "; expected one of " + detail::join(known));
  return *d;
}

}  // namespace

std::map<std::string, std::string> deployment_metadata(const sim::Problem& problem,
                                                       const std::vector<sim::Mode>& modes) {
  std::map<std::string, std::string> m;
  m["sample_time"] = format_number(problem.settings.step);
  std::vector<std::string> names;
  for (const sim::Mode mode : modes) names.emplace_back(sim::to_string(mode));
  m["modes"] = detail::join(names);
  names.clear();
  for (const sim::Scenario& c : problem.cases) names.push_back(c.name);
  m["case_names"] = detail::join(names, " ");
  std::visit(
      [&](const auto& nominal) {
        if constexpr (requires { nominal.model->param_names; }) {
          const model::UrdfModel& u = *nominal.model;
          const std::string kind = u.mjcf ? "mjcf" : "urdf";  // the robot file's key
          m[kind] = fs::absolute(u.file).lexically_normal().string();
          m[kind + "_sha256"] = detail::file_sha256(u.file);
          m["joints"] = detail::join(u.joints, " ");  // the order step() takes them in
          m["urdf_gravity"] = format_number(u.gravity(0)) + " " + format_number(u.gravity(1)) +
                              " " + format_number(u.gravity(2));
          m["urdf_coulomb_velocity"] = format_number(u.coulomb_velocity);
          if (!u.payload_link.empty()) m["urdf_payload_link"] = u.payload_link;
          std::vector<double> own = u.nominal;  // what load_urdf gives without a payload
          if (u.payload_body >= 0) std::fill_n(own.begin() + u.payload_index(), 4, 0.0);
          // The grasped part is the true arm's alone: the controller's model never holds it.
          if (u.grasp.body >= 0)
            std::copy_n(nominal.p.begin() + u.grasp_index(), 4, own.begin() + u.grasp_index());
          // Elastic joints' parameters are the true arm's: the controller's model is rigid.
          const size_t rigid = u.elastic ? static_cast<size_t>(u.elastic_index()) : own.size();
          for (size_t i = 0; i < rigid; ++i)
            if (std::bit_cast<std::uint64_t>(own[i]) != std::bit_cast<std::uint64_t>(nominal.p[i]))
              m[kNominal + u.param_names[i]] = format_number(nominal.p[i]);
        }
      },
      problem.nominal);
  return m;
}

model::AnyPlant urdf_plant(std::shared_ptr<const model::UrdfModel> model, std::vector<double> p) {
  SLTUNE_DEMAND(model->dof() >= 1 && model->dof() <= model::kUrdfJoints &&  // load_urdf's
                p.size() == model->nominal.size());
  model::AnyPlant out;
  [&]<int... N>(std::integer_sequence<int, N...>) {
    ((model->dof() == N + 1 ? void(out = model::UrdfRobotT<N + 1>{model, p}) : void()), ...);
  }
  (std::make_integer_sequence<int, model::kUrdfJoints>{});
  return out;
}

control::AnySampledController load_controller(const std::string& gains_file,
                                              const std::string& case_name,
                                              const std::string& urdf) {
  const GainSet g = load_gains(gains_file);
  const YamlNode meta = recorded(gains_file);
  const control::Design<double>& design = design_for(g, case_name, meta, gains_file);
  const double h = numbers(meta.at("sample_time", "the sample time in s"), 1)[0];
  if (!(h > 0)) meta.at("sample_time", "").fail("expected a sample time > 0 s");

  // The robot's file (`mjcf` or `urdf`): the recorded path, else a file of its name beside the
  // gain file (a folder copied to the robot with both); the hash below decides whether it is
  // the robot.
  const bool mjcf = meta.find("mjcf").has_value();
  const std::string kind = mjcf ? "mjcf" : "urdf", label = mjcf ? "MJCF" : "URDF";
  const YamlNode where =
      meta.at(kind.c_str(), ("the robot's URDF (or MJCF) file" + std::string(kTunedBy)).c_str());
  std::string path = urdf.empty() ? beside(where.string(), gains_file) : urdf;
  if (!fs::is_regular_file(path)) {
    if (!urdf.empty()) throw ConfigError(urdf, "no " + label + " file");
    const std::string near = beside(fs::path(where.string()).filename().string(), gains_file);
    if (!fs::is_regular_file(near))
      where.fail("no " + label + " file " + path + " nor " + near +
                 "; expected the robot the gains were tuned for (or name its copy instead)");
    path = near;
  }
  const YamlNode hash =
      meta.at((kind + "_sha256").c_str(), ("the SHA-256 of the " + label + " file").c_str());
  const std::string actual = detail::file_sha256(path);
  if (actual != hash.string())
    hash.fail("the " + label + " " + path + " has SHA-256 " + actual + ", not the recorded " +
              hash.string() + " of " + where.string() +
              "; expected the file the gains were tuned for");

  UrdfSettings set;
  const std::vector<double> gravity = numbers(meta.at("urdf_gravity", "[x, y, z] in m/s^2"), 3);
  set.gravity = {gravity[0], gravity[1], gravity[2]};
  set.coulomb_velocity = numbers(meta.at("urdf_coulomb_velocity", "in rad/s or m/s"), 1)[0];
  if (auto link = meta.find("urdf_payload_link")) set.payload_link = link->string();
  const auto model = mjcf ? load_mjcf(path, set) : load_urdf(path, set);
  std::vector<double> p = model->nominal;
  for (const auto& [key, value] : meta.entries()) {
    if (key.rfind(kNominal, 0) != 0) continue;
    const std::string name = key.substr(std::string(kNominal).size());
    const auto at = std::find(model->param_names.begin(), model->param_names.end(), name);
    if (at == model->param_names.end())
      value.fail("'" + name + "' is not a parameter of " + path +
                 suggestion(name, model->param_names) + "; expected one of its nominal model's");
    const size_t i = at - model->param_names.begin();
    p[i] = numbers(value, 1)[0];
    const std::string expected = detail::outside_domain(model->params[i], p[i]);
    if (!expected.empty()) value.fail("expected " + expected + " for the " + name);
  }
  return control::AnySampledController::of(urdf_plant(model, std::move(p)), design, h);
}

}  // namespace sltune::io

#include "sltune/io/gains_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>

#include "design_yaml.hpp"
#include "sltune/error.hpp"
#include "sltune/io/controller_file.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

std::string ros_double(double x) {
  std::string s = format_number(x);
  if (s.find_first_of(".en") == std::string::npos) return s + ".0";
  if (s.find('.') == std::string::npos && s.find('e') != std::string::npos)
    s.insert(s.find('e'), ".0");
  return s;
}

void emit_design(YAML::Emitter& out, const control::Design<double>& d) {
  for (int i = 0; i < control::Design<double>::kSize; ++i)
    out << YAML::Key << std::string(control::Design<double>::kNames[i]) << YAML::Value
        << ros_double(d[i]);
}

}  // namespace

const control::Design<double>* GainSet::for_case(const std::string& case_name) const {
  auto it = per_case.find(case_name);
  if (it != per_case.end()) return &it->second;
  return all ? &*all : nullptr;
}

namespace {

/// Reads a gain file; with `problem`, checks it against it.
GainSet read_gains(const std::string& path, const sim::Problem* problem) {
  const YamlNode root = load_yaml_file(path);
  const auto top = root.is_map() ? root.entries() : decltype(root.entries()){};
  if (top.size() != 1)
    root.fail("expected a ROS 2 parameters file with one node: 'NODE: ros__parameters: {...}'");
  GainSet g;
  g.node = top[0].first;
  const YamlNode params = top[0]
                              .second.expect_map({"ros__parameters"})
                              .at("ros__parameters", "the SL design parameters");
  std::vector<std::string> keys = detail::design_names();
  keys.insert(keys.end(), {"cases", "sltune"});
  params.expect_map(keys);
  const auto names = detail::design_names();
  if (std::any_of(names.begin(), names.end(), [&](const auto& k) { return params.has(k); }))
    g.all = detail::read_design(params);
  if (auto cases = params.find("cases")) {
    cases->expect_unique_keys();
    for (const auto& [name, design] : cases->entries()) {
      if (problem != nullptr && problem->find_case(name) < 0) {
        std::vector<std::string> known;
        for (const auto& c : problem->cases) known.push_back(c.name);
        design.fail("case '" + name + "' is not in problem " + problem->name +
                    suggestion(name, known));
      }
      design.expect_map(names);
      g.per_case[name] = detail::read_design(design);
    }
  }
  if (auto meta = params.find("sltune"))
    for (const auto& [k, v] : meta->entries()) g.metadata[k] = v.string();  // entries() checks keys
  if (problem == nullptr) {
    if (!g.all && g.per_case.empty())
      params.fail("no gains; expected k1d ... k2_0, for all cases or under cases.NAME");
    return g;
  }
  for (const auto& c : problem->cases)
    if (g.for_case(c.name) == nullptr)
      params.fail("no gains for case '" + c.name +
                  "'; expected k1d ... k2_0 for all cases or under cases." + c.name);
  return g;
}

}  // namespace

GainSet load_gains(const std::string& path, const sim::Problem& problem) {
  return read_gains(path, &problem);
}

GainSet load_gains(const std::string& path) { return read_gains(path, nullptr); }

void check_node_name(const std::string& name, const std::string& where) {
  const bool ok =
      !name.empty() && name.size() <= 255 &&
      std::all_of(name.begin(), name.end(),
                  [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }) &&
      !std::isdigit(static_cast<unsigned char>(name[0]));
  if (!ok)
    throw ConfigError(where, "'" + name +
                                 "' is not a ROS 2 node name; expected letters, digits and "
                                 "underscores (at most 255), not starting with a digit");
}

void write_gains(const std::string& path, const GainSet& g) {
  check_node_name(g.node, path);
  YAML::Emitter out;
  out << YAML::Comment("SL controller gains written by sltune; a ROS 2 parameters file.");
  out << YAML::BeginMap << YAML::Key << g.node << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "ros__parameters" << YAML::Value << YAML::BeginMap;
  if (g.all) emit_design(out, *g.all);
  if (!g.per_case.empty()) {
    out << YAML::Key << "cases" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, d] : g.per_case) {
      out << YAML::Key << YAML::DoubleQuoted << name << YAML::Value << YAML::BeginMap;
      emit_design(out, d);
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  if (!g.metadata.empty()) {
    out << YAML::Key << "sltune" << YAML::Value << YAML::BeginMap;
    for (const auto& [k, v] : g.metadata)
      out << YAML::Key << YAML::DoubleQuoted << k << YAML::Value << YAML::DoubleQuoted << v;
    out << YAML::EndMap;
  }
  out << YAML::EndMap << YAML::EndMap << YAML::EndMap;
  SLTUNE_DEMAND(out.good());
  write_file_atomic(path, std::string(out.c_str()) + "\n");
}

GainSet gains_from_result(const tune::TuneProblem& problem, const tune::TuneOptions& options,
                          const tune::TuneResult& result) {
  GainSet g;
  if (options.per_case)
    for (size_t i = 0; i < result.designs.size(); ++i)
      g.per_case[result.case_names[i]] = result.designs[i];
  else
    g.all = result.designs.front();
  g.metadata["problem"] = problem.sim.name;
  if (!problem.description.empty()) g.metadata["description"] = problem.description;
  g.metadata["problem_file"] = problem.sim.source;
  g.metadata["optimizer"] = detail::join(options.stages, " -> ");
  g.metadata["seed"] = std::to_string(options.seed);
  std::vector<std::string> obj, margin;
  for (size_t i = 0; i < result.designs.size(); ++i) {
    const control::Design<double>& d = result.designs[i];
    obj.push_back(format_number(result.objectives[i]));
    margin.push_back(format_number(control::condition21_margin(d, d.k1_0, d.k2_0)));
  }
  g.metadata["objective"] = detail::join(obj, " ");
  g.metadata["condition21_margin"] = detail::join(margin, " ");
  g.metadata["feasible"] = result.feasible() ? "true" : "false";
  g.metadata.merge(deployment_metadata(problem.sim, problem.eval.objective.modes));
  return g;
}

void apply_gains(sim::Problem& problem, const GainSet& gains) {
  for (auto& c : problem.cases) {
    const control::Design<double>* d = gains.for_case(c.name);
    SLTUNE_DEMAND(d != nullptr);
    c.design = *d;
  }
}

}  // namespace sltune::io

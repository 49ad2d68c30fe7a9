#include "sltune/io/gains_file.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "design_yaml.hpp"
#include "sltune/error.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/yaml_reader.hpp"

namespace sltune::io {
namespace {

std::string ros_double(double x) {
  std::string s = format_number(x);
  if (s.find_first_of(".en") == std::string::npos) return s + ".0";
  if (s.find('.') == std::string::npos && s.find('e') != std::string::npos)
    s.insert(s.find('e'), ".0");
  return s;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += static_cast<char>(ch);
    } else if (ch < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", ch);
      out += buf;
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

void write_design(std::ostringstream& o, const control::Design<double>& d, const char* indent) {
  for (int i = 0; i < control::Design<double>::kSize; ++i)
    o << indent << control::Design<double>::kNames[i] << ": " << ros_double(d[i]) << "\n";
}

}  // namespace

const control::Design<double>* GainSet::for_case(const std::string& case_name) const {
  auto it = per_case.find(case_name);
  if (it != per_case.end()) return &it->second;
  return all ? &*all : nullptr;
}

GainSet load_gains(const std::string& path, const sim::Problem& problem) {
  const YamlNode root = load_yaml_file(path);
  const auto top = root.is_map() ? root.entries() : decltype(root.entries()){};
  if (top.size() != 1)
    root.fail("expected a ROS 2 parameters file with one node: 'NODE: ros__parameters: {...}'");
  GainSet g;
  g.node = top[0].first;
  const YamlNode params = top[0].second.expect_map({"ros__parameters"}).at(
      "ros__parameters", "the SL design parameters");
  std::vector<std::string> keys = detail::design_names();
  keys.insert(keys.end(), {"cases", "sltune"});
  params.expect_map(keys);
  const auto names = detail::design_names();
  if (std::any_of(names.begin(), names.end(), [&](const auto& k) { return params.has(k); }))
    g.all = detail::read_design(params);
  if (auto cases = params.find("cases")) {
    cases->expect_unique_keys();
    for (const auto& [name, design] : cases->entries()) {
      if (problem.find_case(name) < 0) {
        std::vector<std::string> known;
        for (const auto& c : problem.cases) known.push_back(c.name);
        design.fail("case '" + name + "' is not in problem " + problem.name + suggestion(name, known));
      }
      design.expect_map(names);
      g.per_case[name] = detail::read_design(design);
    }
  }
  if (auto meta = params.find("sltune"))
    for (const auto& [k, v] : meta->entries()) g.metadata[k] = v.string();  // entries() checks keys
  for (const auto& c : problem.cases)
    if (g.for_case(c.name) == nullptr)
      params.fail("no gains for case '" + c.name + "'; expected k1d ... k2_0 for all cases or under cases." + c.name);
  return g;
}

void write_gains(const std::string& path, const GainSet& g) {
  std::ostringstream o;
  o << "# SL controller gains written by sltune; a ROS 2 parameters file.\n";
  o << g.node << ":\n  ros__parameters:\n";
  if (g.all) write_design(o, *g.all, "    ");
  if (!g.per_case.empty()) {
    o << "    cases:\n";
    for (const auto& [name, d] : g.per_case) {
      o << "      " << quoted(name) << ":\n";
      write_design(o, d, "        ");
    }
  }
  if (!g.metadata.empty()) {
    o << "    sltune:\n";
    for (const auto& [k, v] : g.metadata) o << "      " << quoted(k) << ": " << quoted(v) << "\n";
  }
  write_file_atomic(path, o.str());
}

void apply_gains(sim::Problem& problem, const GainSet& gains) {
  for (auto& c : problem.cases) {
    const control::Design<double>* d = gains.for_case(c.name);
    SLTUNE_DEMAND(d != nullptr);
    c.design = *d;
  }
}

}  // namespace sltune::io

#include "sltune/io/outputs.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sltune/error.hpp"

namespace sltune::io {

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw ConfigError(path, "cannot write file");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw ConfigError(path, "cannot write file: " + ec.message());
  }
}

std::string format_number(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string trace_csv(const std::vector<std::string>& columns, const sim::Trace& trace) {
  std::string s;
  for (size_t j = 0; j < columns.size(); ++j) s += (j ? "," : "") + columns[j];
  s += '\n';
  for (int i = 0; i < trace.used; ++i) {
    for (int j = 0; j < trace.rows.cols(); ++j) {
      if (j) s += ',';
      s += format_number(trace.rows(i, j));
    }
    s += '\n';
  }
  return s;
}

namespace {

using nlohmann::ordered_json;

ordered_json num(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

ordered_json per_coord(const std::vector<std::string>& names, const VecX<double>& v) {
  ordered_json j = ordered_json::object();
  for (size_t i = 0; i < names.size(); ++i) j[names[i]] = num(v(i));
  return j;
}

ordered_json window(const std::vector<std::string>& names, const sim::ErrorStats<double>& w,
                    double from) {
  ordered_json j;
  j["from_t"] = from;
  j["samples"] = w.samples;
  j["ise"] = per_coord(names, w.ise);
  VecX<double> rms = VecX<double>::Zero(w.sum_sq.size());
  if (w.samples > 0) rms = (w.sum_sq / w.samples).cwiseSqrt();
  j["rms"] = per_coord(names, rms);
  j["max_abs"] = per_coord(names, w.max_abs);
  return j;
}

}  // namespace

std::string summary_json(const sim::Problem& problem, const std::vector<CaseRun>& runs) {
  const std::vector<std::string> names = problem.coordinates();
  ordered_json root;
  root["problem"] = problem.name;
  root["source"] = problem.source;
  root["coordinates"] = names;
  ordered_json units = ordered_json::object();
  const std::vector<bool> angular = problem.angular();
  for (size_t i = 0; i < names.size(); ++i) units[names[i]] = angular[i] ? "rad" : "m";
  root["coordinate_units"] = units;
  root["units"] = "SI: m and rad for q, m/s and rad/s for qdot, N and N m for u";
  root["step"] = problem.settings.step;
  root["horizon"] = problem.settings.horizon();
  ordered_json cases = ordered_json::array();
  for (const CaseRun& run : runs) {
    const auto& r = run.result;
    const auto& d = run.scenario->design;
    ordered_json c;
    c["case"] = run.scenario->name;
    c["description"] = run.scenario->description;
    c["mode"] = std::string(sim::to_string(run.mode));
    ordered_json g;
    for (int i = 0; i < control::Design<double>::kSize; ++i)
      g[std::string(control::Design<double>::kNames[i])] = d[i];
    c["gains"] = g;
    c["diverged"] = r.diverged;
    c["t_fail"] = num(r.t_fail);
    c["samples"] = r.samples;
    c["whole"] = window(names, r.whole, 0.0);
    c["settled"] = window(names, r.settled, problem.settings.settling_time);
    c["final_error"] = per_coord(names, r.final_error);
    c["peak_abs_u"] = per_coord(names, r.peak_u);
    c["final_k1"] = num(r.final_k1);
    c["final_k2"] = num(r.final_k2);
    c["final_dhat"] = per_coord(names, r.final_dhat);
    c["condition21_margin_initial"] = num(r.margin0);
    c["condition21_margin_min"] = num(r.margin_min);
    cases.push_back(c);
  }
  root["cases"] = cases;
  return root.dump(2) + "\n";
}

}  // namespace sltune::io

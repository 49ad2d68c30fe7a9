#include "sltune/io/outputs.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "json_values.hpp"
#include "text.hpp"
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
  std::string s = detail::join(columns, ",") + "\n";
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

using detail::json_number;
using detail::per_coordinate;

ordered_json window(const std::vector<std::string>& names, const sim::ErrorStats<double>& w,
                    double from) {
  ordered_json j;
  j["from_t"] = from;
  j["samples"] = w.samples;
  j["ise"] = per_coordinate(names, w.ise);
  VecX<double> rms = VecX<double>::Zero(w.sum_sq.size());
  if (w.samples > 0) rms = (w.sum_sq / w.samples).cwiseSqrt();
  j["rms"] = per_coordinate(names, rms);
  j["max_abs"] = per_coordinate(names, w.max_abs);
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
    c["gains"] = detail::design_json(d);
    c["diverged"] = r.diverged;
    c["t_fail"] = json_number(r.t_fail);
    c["samples"] = r.samples;
    c["whole"] = window(names, r.whole, 0.0);
    c["settled"] = window(names, r.settled, problem.settings.settling_time);
    c["final_error"] = per_coordinate(names, r.final_error);
    c["peak_abs_u"] = per_coordinate(names, r.peak_u);
    c["final_k1"] = json_number(r.final_k1);
    c["final_k2"] = json_number(r.final_k2);
    c["final_dhat"] = per_coordinate(names, r.final_dhat);
    c["condition21_margin_initial"] = json_number(r.margin0);
    c["condition21_margin_min"] = json_number(r.margin_min);
    cases.push_back(c);
  }
  root["cases"] = cases;
  return root.dump(2) + "\n";
}

}  // namespace sltune::io

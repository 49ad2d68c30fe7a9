#include "sltune/io/outputs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "json_values.hpp"
#include "posix_io.hpp"
#include "text.hpp"
#include "sltune/error.hpp"
#include "sltune/sim/substeps.hpp"

namespace sltune::io {

bool detail::write_all(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      return false;
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

namespace {

using detail::write_all;

void sync_folder(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // a folder that cannot be opened for reading cannot be synced either
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw IoError(path, "cannot create file", errno);
  const char* failed = nullptr;
  int err = 0;
  const auto fail = [&](const char* what) {
    if (failed == nullptr) failed = what, err = errno;
  };
  if (!write_all(fd, content.data(), content.size()))
    fail("cannot write file");
  else if (::fsync(fd) != 0)
    fail("cannot sync file");
  if (::close(fd) != 0) fail("cannot close file");
  if (failed == nullptr && ::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename file into place");
  if (failed != nullptr) {
    ::unlink(tmp.c_str());
    throw IoError(path, failed, err);
  }
  sync_folder(path);
}

void make_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir, "cannot create output folder", ec.value());
  const std::string probe = dir + "/.sltune-probe." + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw IoError(dir, "output folder is not writable", errno);
  const bool ok = write_all(fd, "\n", 1);
  const int err = errno;
  ::close(fd);
  ::unlink(probe.c_str());
  if (!ok) throw IoError(dir, "output folder is not writable", err);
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
    c["substeps"] = sim::substeps(problem.truth, *run.scenario, problem.settings, run.mode);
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

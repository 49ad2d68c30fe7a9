#include "task_reference.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sltune/error.hpp"
#include "sltune/io/outputs.hpp"
#include "problem_yaml.hpp"
#include "text.hpp"

namespace sltune::io::detail {
namespace {

/// Index of `name` in `coords`, or -1.
int find(const std::vector<std::string>& coords, const std::string& name) {
  for (size_t i = 0; i < coords.size(); ++i)
    if (coords[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<sim::CoordReference> of_paths(std::vector<sim::Path> paths) {
  std::vector<sim::CoordReference> out(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) out[i].path = std::move(paths[i]);
  return out;
}

/// {coord: number}, every coordinate when `all`, the others `fallback`.
std::vector<double> coord_values(const YamlNode& n, const std::vector<std::string>& coords,
                                 bool all, double fallback) {
  if (!n.is_map()) n.fail("expected a mapping from coordinate name to number");
  n.expect_map(coords);
  std::vector<double> v(coords.size(), fallback);
  for (size_t i = 0; i < coords.size(); ++i) {
    if (auto x = n.find(coords[i]))
      v[i] = x->number();
    else if (all)
      n.fail("expected a value for every coordinate; '" + coords[i] + "' has none");
  }
  return v;
}

std::vector<sim::CoordReference> read_waypoints(const YamlNode& list,
                                                const std::vector<std::string>& coords) {
  if (!list.is_sequence()) list.fail("expected a list of waypoints {t, q, qdot, qddot}");
  const size_t n = coords.size();
  std::vector<double> t;
  std::vector<std::vector<double>> y(n), v(n), a(n);
  for (const YamlNode& w : list.items("waypoints {t, q, qdot, qddot}")) {
    w.expect_map(keys("reference.waypoints"));
    const YamlNode tn = w.at("t", "the waypoint's time in s");
    const double ti = tn.number();
    if (t.empty() && ti != 0) tn.fail("expected the first waypoint at t: 0, got " + tn.string());
    if (!t.empty() && !(ti > t.back()))
      tn.fail("expected a time after the previous waypoint's " + format_number(t.back()) +
              " s, got " + tn.string());
    t.push_back(ti);
    const std::vector<double> q = coord_values(w.at("q", "the position of every coordinate"),
                                               coords, true, 0.0);
    std::vector<double> qd(n, 0.0), qdd(n, 0.0);
    if (auto d = w.find("qdot")) qd = coord_values(*d, coords, false, 0.0);
    if (auto d = w.find("qddot")) qdd = coord_values(*d, coords, false, 0.0);
    for (size_t i = 0; i < n; ++i) {
      y[i].push_back(q[i]);
      v[i].push_back(qd[i]);
      a[i].push_back(qdd[i]);
    }
  }
  if (t.empty()) list.fail("expected at least one waypoint");
  std::vector<sim::Path> paths;
  for (size_t i = 0; i < n; ++i) paths.push_back(sim::quintic_path(t, y[i], v[i], a[i]));
  return of_paths(std::move(paths));
}

/// Splits a CSV line at commas; `cols` gets each field's 1-based column.
std::vector<std::string> fields(const std::string& line, std::vector<int>& cols) {
  std::vector<std::string> out;
  cols.clear();
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    std::string f = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t lead = f.find_first_not_of(" \t");
    const size_t trail = f.find_last_not_of(" \t");
    cols.push_back(static_cast<int>(start + (lead == std::string::npos ? 0 : lead)) + 1);
    out.push_back(lead == std::string::npos ? "" : f.substr(lead, trail - lead + 1));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

std::vector<sim::CoordReference> read_csv(const YamlNode& node, const std::vector<std::string>& coords,
                                          double horizon, std::string& path_out) {
  std::filesystem::path path = node.string();
  if (path.is_relative()) path = std::filesystem::path(node.file()).parent_path() / path;
  path_out = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!std::filesystem::is_regular_file(path) || !in)
    node.fail("cannot read the trajectory file " + path.string());
  const std::string file = path.string();
  auto fail = [&](int line, int col, const std::string& what) {
    throw ConfigError(file, line, col, what);
  };

  // The header: t, then per coordinate its position and optionally qdot:<c> and qddot:<c>.
  const size_t n = coords.size();
  enum Kind { kQ, kQd, kQdd };
  std::vector<std::array<int, 3>> column(n, {-1, -1, -1});  // per coordinate and kind: field
  std::string line;
  int line_no = 0;
  std::vector<int> cols;
  std::vector<std::string> head;
  while (head.empty() && std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") != std::string::npos) head = fields(line, cols);
  }
  if (head.empty()) fail(1, 1, "no header; expected a first line t,<coordinate>,...");
  const int header_line = line_no;
  if (head[0] != "t")
    fail(header_line, cols[0], "the first column is '" + head[0] + "'; expected t (time in s)");
  for (size_t f = 1; f < head.size(); ++f) {
    const std::string& h = head[f];
    const Kind kind = h.rfind("qddot:", 0) == 0 ? kQdd : h.rfind("qdot:", 0) == 0 ? kQd : kQ;
    const std::string name = h.substr(kind == kQdd ? 6 : kind == kQd ? 5 : 0);
    const int i = find(coords, name);
    if (i < 0)
      fail(header_line, cols[f],
           "unknown column '" + h + "'" + suggestion(name, coords) +
               "; expected a coordinate, qdot:<coordinate> or qddot:<coordinate> of " +
               join(coords));
    if (column[i][kind] >= 0) fail(header_line, cols[f], "column '" + h + "' appears twice");
    column[i][kind] = static_cast<int>(f);
  }
  for (size_t i = 0; i < n; ++i) {
    if (column[i][kQ] < 0)
      fail(header_line, 1, "no column for coordinate '" + coords[i] + "'; expected every one of " +
                               join(coords));
    if ((column[i][kQd] < 0) != (column[i][kQdd] < 0))
      fail(header_line, cols[std::max(column[i][kQd], column[i][kQdd])],
           "'" + coords[i] + "' has one of qdot:" + coords[i] + " and qddot:" + coords[i] +
               "; expected both (or neither: a spline through the positions gives them)");
  }

  std::vector<double> t;
  std::vector<std::vector<double>> data(head.size());
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const std::vector<std::string> row = fields(line, cols);
    if (row.size() != head.size())
      fail(line_no, cols[std::min(row.size(), head.size()) - 1],
           std::to_string(row.size()) + " fields; expected " + std::to_string(head.size()) +
               " as in the header");
    for (size_t f = 0; f < row.size(); ++f) {
      char* end = nullptr;
      const double x = std::strtod(row[f].c_str(), &end);
      if (row[f].empty() || *end != '\0' || !std::isfinite(x))
        fail(line_no, cols[f], "'" + row[f] + "' in column " + head[f] + "; expected a finite number");
      if (f == 0 && !t.empty() && !(x > t.back()))
        fail(line_no, cols[f],
             "t = " + row[f] + " after t = " + format_number(t.back()) + "; expected t strictly increasing");
      data[f].push_back(x);
      if (f == 0) t.push_back(x);
    }
  }
  if (t.size() < 2) fail(line_no, 1, "fewer than two rows; expected samples covering [0, horizon]");
  if (t.front() > 0) fail(header_line + 1, 1, "the first t is " + format_number(t.front()) +
                                              "; expected samples from t = 0");
  if (t.back() < horizon * (1 - 1e-12))
    fail(line_no, 1, "the last t is " + format_number(t.back()) + "; expected samples up to the horizon, " +
                         format_number(horizon) + " s");

  std::vector<sim::Path> paths;
  for (size_t i = 0; i < n; ++i) {
    const std::vector<double>& y = data[column[i][kQ]];
    paths.push_back(column[i][kQd] < 0 ? sim::spline_path(t, y)
                                       : sim::quintic_path(t, y, data[column[i][kQd]],
                                                           data[column[i][kQdd]]));
  }
  return of_paths(std::move(paths));
}

}  // namespace

bool is_task_reference(const YamlNode& ref) {
  if (!ref.is_map()) return false;
  const auto entries = ref.entries();
  if (entries.size() != 1) return false;
  const auto& [key, value] = entries[0];
  return (key == "waypoints" && value.is_sequence()) ||
         (key == "file" && !value.is_map() && !value.is_sequence());
}

std::vector<sim::CoordReference> read_task_reference(const YamlNode& ref,
                                                     const std::vector<std::string>& coords,
                                                     double horizon, std::string& file) {
  if (auto w = ref.find("waypoints")) return read_waypoints(*w, coords);
  return read_csv(ref.at("file", "a CSV file"), coords, horizon, file);
}

}  // namespace sltune::io::detail

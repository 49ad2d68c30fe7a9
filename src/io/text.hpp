// Internal: the small text helpers every io writer and reader shares (lists, short numbers).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace sltune::io::detail {

/// The items of `v` with `sep` between them.
inline std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

/// `x` with `digits` significant digits for people: "–" for NaN, "never" for infinity.
inline std::string short_number(double x, int digits = 4) {
  if (std::isnan(x)) return "–";
  if (std::isinf(x)) return "never";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

/// `text` on one line: its line breaks and the spaces around them one space, none at the end
/// (another library's message in a one-line error).
inline std::string one_line(const std::string& text) {
  std::string out;
  bool space = false;
  for (const char c : text) {
    if (c == '\n' || c == '\r' || c == ' ' || c == '\t') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

}  // namespace sltune::io::detail

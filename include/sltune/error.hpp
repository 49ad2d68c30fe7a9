// Two error tiers: SLTUNE_DEMAND for internal invariants (a bug: abort with file:line) and
// ConfigError for bad user input, thrown only at the boundary (io, options) with file:line:col.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace sltune {

/// Bad user input. `what()` is one line: `FILE:LINE:COL: what is wrong, what was expected`
/// (line and column 1-based; omitted when the problem has no position, e.g. a missing file).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, int line, int col, const std::string& message)
      : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " +
                           message) {}
  ConfigError(const std::string& file, const std::string& message)
      : std::runtime_error(file + ": " + message) {}
};

}  // namespace sltune

#define SLTUNE_DEMAND(cond)                                                                  \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      std::fprintf(stderr, "%s:%d: internal error: SLTUNE_DEMAND(%s) failed\n", __FILE__,    \
                   __LINE__, #cond);                                                         \
      std::abort();                                                                          \
    }                                                                                        \
  } while (false)

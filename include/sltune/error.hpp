// Three error tiers: SLTUNE_DEMAND for internal invariants (a bug: abort with file:line),
// ConfigError for bad user input, thrown only at the boundary (io, options) with file:line:col,
// and IoError for a file the program could not write (full disk, read-only folder).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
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

/// A write that failed: `what()` is `PATH: what failed: strerror(errno)`. The CLI exits 3.
class IoError : public std::runtime_error {
 public:
  IoError(const std::string& path, const std::string& message, int errnum)
      : std::runtime_error(path + ": " + message + ": " + std::strerror(errnum)) {}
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

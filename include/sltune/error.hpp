// Error tiers: SLTUNE_DEMAND for internal invariants (a bug: abort with file:line), and below
// sltune::Error: ConfigError for bad user input, thrown only at the boundary (io, options) with
// file:line:col, IoError for a file the program could not write (full disk, read-only folder)
// and ArgumentError for a caller's bad argument to a public function.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace sltune {

/// The base of the errors a caller of sltune handles: ConfigError, IoError, ArgumentError.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad user input. `what()` is one line: `FILE:LINE:COL: what is wrong, what was expected`
/// (line and column 1-based; omitted when the problem has no position, e.g. a missing file).
class ConfigError : public Error {
 public:
  ConfigError(const std::string& file, int line, int col, const std::string& message)
      : Error(file + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " + message) {}
  ConfigError(const std::string& file, const std::string& message) : Error(file + ": " + message) {}
};

/// A write that failed: `what()` is `PATH: what failed: strerror(errno)`. The CLI exits 3.
class IoError : public Error {
 public:
  IoError(const std::string& path, const std::string& message, int errnum)
      : Error(path + ": " + message + ": " + std::strerror(errnum)) {}
};

/// A public function called with an argument it cannot take: `what()` names the function,
/// what it was given and what it expects.
class ArgumentError : public Error {
 public:
  using Error::Error;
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

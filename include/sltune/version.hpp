// What this build of sltune is: its version and how it was compiled (for benchmarks, reports
// and anything that must tell one build's numbers from another's).
#pragma once

#include <string>

namespace sltune {

/// The project version, e.g. "0.1.0".
std::string version();
/// Compiler, build type, compile flags and whether it targets this machine's instruction set.
std::string build_info();

}  // namespace sltune

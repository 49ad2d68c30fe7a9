#include "sltune/version.hpp"

namespace sltune {

std::string version() { return SLTUNE_VERSION; }
std::string build_info() { return SLTUNE_BUILD_INFO; }

}  // namespace sltune

// The one place the rollout template is instantiated (Ceres headers are heavy).
#include <ceres/jet.h>

#include "sltune/sim/rollout_impl.hpp"

namespace sltune::sim {

std::string_view to_string(Mode m) { return m == Mode::kContinuous ? "continuous" : "sampled"; }

#define SLTUNE_ROLLOUT_INSTANTIATE(P) SLTUNE_ROLLOUT_TEMPLATES(P, )
SLTUNE_PLANTS(SLTUNE_ROLLOUT_INSTANTIATE)

}  // namespace sltune::sim

// The reference rollout's instantiations for the URDF trees.
#include <ceres/jet.h>

#include "rollout_impl.hpp"

namespace sltune::sim {

#define SLTUNE_ROLLOUT_INSTANTIATE(P) SLTUNE_ROLLOUT_TEMPLATES(P, )
SLTUNE_URDF_PLANTS(SLTUNE_ROLLOUT_INSTANTIATE)

}  // namespace sltune::sim

// Where the rollout template is instantiated (Ceres headers are heavy): the closed-form plants
// here, the URDF trees in the files the build generates from urdf_instances.cpp.in.
#include <ceres/jet.h>

#include "rollout_impl.hpp"

namespace sltune::sim {

std::string_view to_string(Mode m) { return m == Mode::kContinuous ? "continuous" : "sampled"; }

#define SLTUNE_ROLLOUT_INSTANTIATE(P) SLTUNE_ROLLOUT_TEMPLATES(P, )
SLTUNE_CLOSED_FORM_PLANTS(SLTUNE_ROLLOUT_INSTANTIATE)

}  // namespace sltune::sim

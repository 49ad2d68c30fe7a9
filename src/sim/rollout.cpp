// The one place the rollout template is instantiated (Ceres headers are heavy).
#include <ceres/jet.h>

#include "sltune/sim/rollout_impl.hpp"

namespace sltune::sim {

std::string_view to_string(Mode m) { return m == Mode::kContinuous ? "continuous" : "sampled"; }

#define SLTUNE_ROLLOUT_INSTANTIATE(P, T)                                                \
  template RolloutResult<T> rollout<P, T>(const P&, const P&, const Scenario&,          \
                                          const SimSettings&, const control::Design<T>&, \
                                          Trace*);
SLTUNE_ROLLOUT_INSTANTIATE(model::PprRobot, double)
SLTUNE_ROLLOUT_INSTANTIATE(model::TwoLinkArm, double)
SLTUNE_ROLLOUT_INSTANTIATE(model::PprRobot, Jet8)
SLTUNE_ROLLOUT_INSTANTIATE(model::TwoLinkArm, Jet8)

}  // namespace sltune::sim

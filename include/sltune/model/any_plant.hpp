// The plants a problem file can name, as one closed set (a std::variant): the code that runs a
// problem dispatches once on the plant type and is fully typed below that.
#pragma once

#include <variant>

#include "sltune/model/ppr_robot.hpp"
#include "sltune/model/two_link_arm.hpp"

namespace sltune::model {

using AnyPlant = std::variant<PprRobot, TwoLinkArm>;

}  // namespace sltune::model

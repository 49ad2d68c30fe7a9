// The plants a problem file can name, as one list: AnyPlant (a closed std::variant, so the code
// that runs a problem dispatches once on the plant type and is fully typed below it), the
// loader's `model:` names and the explicit instantiations of the rollouts all follow from it.
#pragma once

#include <variant>

#include "sltune/model/ppr_robot.hpp"
#include "sltune/model/two_link_arm.hpp"
#include "sltune/model/urdf_robot.hpp"

/// Calls X(Plant) for every plant type of sltune::model, in a fixed order (the first is the one
/// a default AnyPlant holds). A plant is its header, included above, and its entry here.
/// Every URDF plant size has its entry (the coordinates are a compile-time size), up to
/// SLTUNE_URDF_JOINTS (CMake's option of that name, 1 to 7, the same for the library and
/// everything built on it; 7 unless a check build needs fewer); their instantiations are in
/// files of their own, which compile in parallel.
#ifndef SLTUNE_URDF_JOINTS
#define SLTUNE_URDF_JOINTS 7
#endif
#if SLTUNE_URDF_JOINTS < 1 || SLTUNE_URDF_JOINTS > 7
#error "SLTUNE_URDF_JOINTS: expected 1 to 7"
#endif
#define SLTUNE_CLOSED_FORM_PLANTS(X) X(PprRobot) X(TwoLinkArm)
#define SLTUNE_URDF_PLANTS_1(X) X(UrdfRobot1)
#define SLTUNE_URDF_PLANTS_2(X) SLTUNE_URDF_PLANTS_1(X) X(UrdfRobot2)
#define SLTUNE_URDF_PLANTS_3(X) SLTUNE_URDF_PLANTS_2(X) X(UrdfRobot3)
#define SLTUNE_URDF_PLANTS_4(X) SLTUNE_URDF_PLANTS_3(X) X(UrdfRobot4)
#define SLTUNE_URDF_PLANTS_5(X) SLTUNE_URDF_PLANTS_4(X) X(UrdfRobot5)
#define SLTUNE_URDF_PLANTS_6(X) SLTUNE_URDF_PLANTS_5(X) X(UrdfRobot6)
#define SLTUNE_URDF_PLANTS_7(X) SLTUNE_URDF_PLANTS_6(X) X(UrdfRobot7)
#define SLTUNE_URDF_PLANTS_OF_(N, X) SLTUNE_URDF_PLANTS_##N(X)
#define SLTUNE_URDF_PLANTS_OF(N, X) SLTUNE_URDF_PLANTS_OF_(N, X)
#define SLTUNE_URDF_PLANTS(X) SLTUNE_URDF_PLANTS_OF(SLTUNE_URDF_JOINTS, X)
#define SLTUNE_PLANTS(X) SLTUNE_CLOSED_FORM_PLANTS(X) SLTUNE_URDF_PLANTS(X)

namespace sltune::model {

using UrdfRobot1 = UrdfRobotT<1>;
using UrdfRobot2 = UrdfRobotT<2>;
using UrdfRobot3 = UrdfRobotT<3>;
using UrdfRobot4 = UrdfRobotT<4>;
using UrdfRobot5 = UrdfRobotT<5>;
using UrdfRobot6 = UrdfRobotT<6>;
using UrdfRobot7 = UrdfRobotT<7>;

/// The largest URDF tree this build instantiates (SLTUNE_URDF_JOINTS).
inline constexpr int kUrdfJoints = SLTUNE_URDF_JOINTS;

/// std::variant<P...>; the placeholder lets the list expand as ", P" for every P.
template <class Placeholder, class... P>
using VariantAfter = std::variant<P...>;

#define SLTUNE_PLANT_AFTER_COMMA(P) , P
using AnyPlant = VariantAfter<void SLTUNE_PLANTS(SLTUNE_PLANT_AFTER_COMMA)>;
#undef SLTUNE_PLANT_AFTER_COMMA

}  // namespace sltune::model

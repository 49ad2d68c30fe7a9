// Shared fixtures of the tests: the paper's parameter tables and small helpers.
#pragma once

#include <string>

#include "sltune/model/ppr_robot.hpp"
#include "sltune/model/two_link_arm.hpp"

namespace sltune::test {

inline model::PprRobot ppr_table1() { return {{5, 10, 15, 1.5, 0.5}}; }   // true plant
inline model::PprRobot ppr_table2() { return {{4, 8, 12, 1.7, 0.8}}; }    // nominal model
/// m1 m2 l1 l2 lc1 lc2 I1 I2 g
inline model::TwoLinkArm arm_example() { return {{2.0, 1.5, 1.0, 0.8, 0.5, 0.4, 0.17, 0.08, 9.81}}; }

inline std::string source_path(const std::string& rel) { return std::string(SLTUNE_SOURCE_DIR) + "/" + rel; }

}  // namespace sltune::test

// The public API of sltune in one include.
#pragma once

#include "sltune/control/sl_controller.hpp"
#include "sltune/error.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/model/any_plant.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune {
using io::load_problem;
using sim::Problem;
using sim::simulate;
}  // namespace sltune

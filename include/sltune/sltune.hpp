// The public API of sltune in one include.
#pragma once

#include "sltune/app/checks.hpp"
#include "sltune/app/crosscheck.hpp"
#include "sltune/app/run_tune.hpp"
#include "sltune/app/session.hpp"
#include "sltune/app/verdict.hpp"
#include "sltune/control/sl_controller.hpp"
#include "sltune/error.hpp"
#include "sltune/eval/compare.hpp"
#include "sltune/eval/evaluator.hpp"
#include "sltune/eval/verify.hpp"
#include "sltune/io/compare_report.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/journal.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/tune_report.hpp"
#include "sltune/io/verify_report.hpp"
#include "sltune/model/any_plant.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/real_loop.hpp"
#include "sltune/sim/robot.hpp"
#include "sltune/sim/rollout.hpp"
#include "sltune/tune/tuner.hpp"
#include "sltune/version.hpp"

namespace sltune {
using eval::Evaluator;
using io::load_problem;
using io::load_tune_problem;
using sim::Problem;
using sim::simulate;
}  // namespace sltune

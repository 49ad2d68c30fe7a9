// The verdict of a tuning run: the tuned gains against the problem's own on the validation
// plants and the true plant, and whether to adopt them. The app layer alone decides it; io
// writes it (io::verdict_line, the reports).
#pragma once

#include "sltune/eval/compare.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::app {

/// The tuned gains of `result` (set 0) against the problem's own (the last set) on the
/// validation plants and the true plant (eval::compare_standard), judged by the problem's
/// constraints (eval::adoption): `problem` is the one the set was tuned for, at its budget.
eval::Verdict verdict(const tune::TuneProblem& problem, const tune::TuneResult& result,
                      int threads = 0);

}  // namespace sltune::app

// The verdict of a tuning run: the tuned gains against the problem's own on the validation
// plants and the true plant, on the whole uncertainty box (verify's worst-case search and its
// certificate) and on their neighbourhood (rounded, +-1 %), and whether to adopt them. The app
// layer alone decides it; io writes it (io::verdict_line, the reports).
#pragma once

#include "sltune/eval/compare.hpp"
#include "sltune/eval/verify.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::app {

/// The share of the tune's rollouts the verdict's box search and certificate may take.
inline constexpr double kBoxShare = 0.2;

/// verify's options for the verdict's box run within `rollouts` plant runs over the problem's
/// (case, mode)s: half of them for the certificate (at most verify's 688 plants, epsilon
/// 1 %, beta 1e-3; at least 16), a quarter for the global search, a quarter for the polish.
eval::VerifyOptions box_options(const tune::TuneProblem& problem, double rollouts, int threads);

/// The tuned gains of `result` (set 0) against the problem's own (the last set) on the
/// validation plants and the true plant (eval::compare_standard), judged by the problem's
/// constraints (eval::adoption): `problem` is the one the set was tuned for, at its budget.
/// With `box`, also the box run (box_options at kBoxShare of the tune's rollouts) and the
/// neighbourhood: a set diverging on a plant of the box, on more of the certificate's plants
/// than constraints.certificate_divergence allows, or with a diverging neighbour is not adopted.
/// An interrupted result is judged on the validation plants alone (it is written at once).
/// `progress` hears each step as it starts (the validation plants, the ideal loop, the box's
/// steps, the neighbourhood), as "verdict: ...".
eval::Verdict verdict(const tune::TuneProblem& problem, const tune::TuneResult& result,
                      int threads = 0, bool box = true, const eval::StepFn& progress = {});

/// What a tune's verdict costs in evaluations of the training set (its rollouts over one
/// evaluation's): `fixed` (the validation and true plants for two sets, again on the ideal loop,
/// the neighbourhood's sets) plus `share` times the tune's evaluations (the box). For an ETA.
struct VerdictCost {
  double fixed = 0, share = 0;
};
VerdictCost verdict_cost(const tune::TuneProblem& problem, bool box = true);

}  // namespace sltune::app

// Rank 0's evaluation log (io::Journal) shared with the other MPI ranks: rank 0 replays and
// records, every rank learns what it found, so that all ranks' optimisers take the same path
// and all stop together when the log fails.
#pragma once

#include "sltune/tune/tuner.hpp"

namespace sltune::tune {

class SharedLog : public EvaluationLog {
 public:
  /// `rank0_log`: the log on rank 0, ignored on the others.
  explicit SharedLog(EvaluationLog* rank0_log) : log_(rank0_log) {}
  /// Rank 0's replay on every rank; rank 0's error rethrown there, a RankFailure elsewhere.
  const eval::Evaluation* replay(int index, const std::vector<double>& x, bool gradient) override;
  /// Recorded on rank 0; its error rethrown there, a RankFailure elsewhere.
  void record(int index, int stage, const std::vector<double>& x, bool gradient,
              const eval::Evaluation& e) override;
  /// Rank 0's answer, sent with the replayed record.
  bool unconfirmed(int index) const override { return index == unconfirmed_; }
  /// Confirmed on rank 0; its error rethrown there, a RankFailure elsewhere.
  void confirm(int index, const eval::Evaluation& fresh) override;

 private:
  EvaluationLog* log_;
  eval::Evaluation replayed_;
  int unconfirmed_ = 0;
};

}  // namespace sltune::tune

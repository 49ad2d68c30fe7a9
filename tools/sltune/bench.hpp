// `sltune bench`: the figures of the hot loop on this machine (rollouts, batches, gradients,
// threads, a whole evaluation and the default tune), as a table or one JSON object.
#pragma once

#include <string>

namespace sltune::cli {

struct BenchArgs {
  std::string problem;  ///< the problem measured (default: the shipped problems/ppr_robust.yaml)
  int threads = 0;      ///< 0: all cores
  bool json = false;
  bool skip_tune = false;
  bool scaling = false;  ///< also how an evaluation grows with plants and horizon
};

int run_bench(const BenchArgs& args);

}  // namespace sltune::cli

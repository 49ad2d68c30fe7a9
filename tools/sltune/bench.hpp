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
  bool rollout_only = false;  ///< only the Case I rollout, one plant and a batch (seconds)
  bool scaling = false;  ///< also how an evaluation grows with plants and horizon
  std::string urdf_ppr;  ///< the PPR robot from its URDF (problems/ppr_paper_urdf.yaml)
  std::string urdf6;     ///< a 6-axis arm from its URDF (problems/ur5e_robust.yaml)
  std::string urdf7;     ///< a 7-axis arm at 1 kHz from its URDF (problems/panda_robust.yaml)
};

int run_bench(const BenchArgs& args);

}  // namespace sltune::cli

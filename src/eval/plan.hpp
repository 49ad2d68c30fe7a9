// The work of an evaluation laid out before it runs, for the Evaluator and compare alike: jobs
// (group-major: job = group x plants + plant, a group one (case, mode) or (set, case, mode)) in
// items a thread runs at once (a SIMD batch of plants by job index, or one plant with Jets),
// items in blocks of at most Evaluator::kBlockPlants plants of one group (one logical batch:
// the unit of the reduction and of a rank's share), and blocks in consecutive shares per MPI
// rank. Items and blocks follow job indices alone, so a plant's lane and its result are the same
// for any thread or rank count; which rank runs a block follows measured time and changes no
// result. Internal to src/eval.
#pragma once

#include <chrono>
#include <variant>
#include <vector>

#include "sltune/eval/evaluator.hpp"
#include "sltune/sim/fast_rollout.hpp"

namespace sltune::eval::detail {

/// Work for one thread: jobs order[first, first + count) of one group; with `jet`, one job with
/// derivatives, else a batch of values.
struct Item {
  int first = 0, count = 0;
  bool jet = false;
};

/// The blocks [first, last) of a plan a rank runs, which hold its jobs [first_job, last_job).
struct Share {
  int first = 0, last = 0;
  int first_job = 0, last_job = 0;
};

/// Items in blocks: block b holds jobs [block_job[b], block_job[b + 1]) of one group, run by
/// items [block_item[b], block_item[b + 1]).
struct Plan {
  /// `groups` x `plants` jobs; where jet_plants[p] (empty: nowhere), plant p's jobs run alone
  /// with Jets.
  Plan(int groups, int plants, const std::vector<char>& jet_plants = {});
  Plan() = default;
  int blocks() const { return static_cast<int>(block_job.size()) - 1; }
  int group_blocks(int g) const { return first_block[g + 1] - first_block[g]; }
  /// The blocks of rank `rank` of cluster::size(): consecutive runs of about equal weight.
  Share share(int rank) const;
  /// Weighs the blocks by `seconds` (per block: what running it took), for the next shares;
  /// called with the same numbers on every rank. Which rank runs a block changes no result
  /// (the reduction's tree has one shape), only how evenly the ranks are loaded.
  void balance(const std::vector<double>& seconds) const;

  std::vector<int> order;
  std::vector<Item> items;
  std::vector<int> block_job{0}, block_item{0};
  std::vector<int> first_block{0};  ///< per group, its first block; then blocks()
  /// Per rank, its first block, then blocks() (empty: by count, until balance is called).
  mutable std::vector<int> rank_first;
};

/// What every rollout of a plan reads: the problem, the true plants and a time grid per problem
/// case and mode. A plant's disturbance scale is applied as its batch is formed (no scenario is
/// held per plant: at 10^6 plants they would outweigh everything else).
struct RolloutInputs {
  RolloutInputs(const sim::Problem& problem, std::vector<PlantSample> plants);
  int size() const { return static_cast<int>(plants.size()); }
  /// The grid of case c in `mode`, with the substeps of the set: the problem's, or with `auto`
  /// the most any of its plants (or the problem's true plant) needs there, so that a plant's
  /// result does not depend on the batch it is in.
  const sim::CaseGrid& grid(int c, sim::Mode mode) const {
    return grids[grid_of[2 * c + (mode == sim::Mode::kSampled ? 1 : 0)]];
  }

  const sim::Problem& problem;
  std::vector<PlantSample> plants;
  std::vector<sim::CaseGrid> grids;
  std::vector<int> grid_of;  ///< per case, continuous then sampled: its grid (shared by the
                             ///< two modes when their substeps agree)
  bool scaled = false;       ///< some plant scales the disturbance
  double sampled_gain = 0;   ///< SimSettings::sampled_gain of the sampled runs
  double bandwidth = 0;      ///< SimSettings::bandwidth of every run [rad/s]
};

/// `into` (a copy of `base`) with base's disturbance times `factor`, without allocating; the
/// same bits as Disturbance::scale on a copy.
inline void scale_disturbance(const sim::Scenario& base, double factor, sim::Scenario& into) {
  for (size_t i = 0; i < base.disturbance.constant.size(); ++i)
    into.disturbance.constant[i] = base.disturbance.constant[i] * factor;
  for (size_t k = 0; k < base.disturbance.pulses.size(); ++k)
    into.disturbance.pulses[k].magnitude = base.disturbance.pulses[k].magnitude * factor;
  for (size_t k = 0; k < base.disturbance.pushes.size(); ++k) {
    into.disturbance.pushes[k].force = base.disturbance.pushes[k].force * factor;
    into.disturbance.pushes[k].moment = base.disturbance.pushes[k].moment * factor;
  }
}

/// Where a group runs: its problem case and mode.
struct Place {
  int c = 0;
  sim::Mode mode = sim::Mode::kContinuous;
};

/// One item ready to run: `count` jobs of problem case `c`, their true plants and scenarios.
template <class P>
struct Batch {
  const int* jobs = nullptr;
  int count = 0, c = 0;
  bool jet = false;
  const P* truths[sim::kMaxBatchWidth] = {};
  const sim::Scenario* scenarios[sim::kMaxBatchWidth] = {};
  const P* nominal = nullptr;
  const sim::CaseGrid* grid = nullptr;
  sim::SimSettings settings;
};

/// Runs the items of `share` in parallel (OpenMP, `threads`), run(Batch<P>) each, where
/// places[g] says where group g runs; with `seconds`, the wall time of each item (indexed from
/// the share's first item).
template <class Run>
void run_items(const RolloutInputs& in, const Plan& plan, const Share& share, int threads,
               const std::vector<Place>& places, Run&& run, double* seconds = nullptr) {
  const int np = in.size(), nc = static_cast<int>(in.problem.cases.size());
  const int first = plan.block_item[share.first], last = plan.block_item[share.last];
#pragma omp parallel num_threads(threads)
  {
    // With scaled disturbances, per lane a copy of every case's scenario to scale in place.
    std::vector<sim::Scenario> lanes;
    if (in.scaled)
      for (int l = 0; l < sim::kMaxBatchWidth; ++l)
        lanes.insert(lanes.end(), in.problem.cases.begin(), in.problem.cases.end());
#pragma omp for schedule(dynamic)
    for (int it = first; it < last; ++it) {
      const Item& item = plan.items[it];
      const Place& place = places[plan.order[item.first] / np];
      std::visit(
          [&](const auto& nominal) {
            using P = std::decay_t<decltype(nominal)>;
            Batch<P> b;
            b.jobs = plan.order.data() + item.first;
            b.count = item.count;
            b.c = place.c;
            b.jet = item.jet;
            for (int l = 0; l < item.count; ++l) {
              const PlantSample& plant = in.plants[b.jobs[l] % np];
              b.truths[l] = &std::get<P>(plant.plant);
              b.scenarios[l] = &in.problem.cases[place.c];
              if (!in.scaled) continue;
              sim::Scenario& mine = lanes[l * nc + place.c];
              scale_disturbance(in.problem.cases[place.c], plant.disturbance_scale, mine);
              b.scenarios[l] = &mine;
            }
            b.nominal = &nominal;
            b.grid = &in.grid(place.c, place.mode);
            b.settings = in.problem.settings;
            b.settings.mode = place.mode;
            if (place.mode == sim::Mode::kSampled) b.settings.sampled_gain = in.sampled_gain;
            b.settings.bandwidth = in.bandwidth;
            const auto t0 = std::chrono::steady_clock::now();
            run(b);
            if (seconds != nullptr)
              seconds[it - first] =
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          },
          in.problem.nominal);
    }
  }
}

}  // namespace sltune::eval::detail

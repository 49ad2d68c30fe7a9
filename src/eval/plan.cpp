#include "plan.hpp"

#include <algorithm>

#include "sltune/error.hpp"
#include "sltune/eval/cluster.hpp"
#include "sltune/sim/substeps.hpp"

namespace sltune::eval::detail {

Plan::Plan(int groups, int plants, const std::vector<char>& jet_plants) {
  const size_t width = static_cast<size_t>(sim::batch_width());
  std::vector<int> batch;
  auto flush = [&] {
    if (batch.empty()) return;
    items.push_back({static_cast<int>(order.size()), static_cast<int>(batch.size()), false});
    order.insert(order.end(), batch.begin(), batch.end());
    batch.clear();
  };
  for (int g = 0; g < groups; ++g) {
    for (int p0 = 0; p0 < plants; p0 += Evaluator::kBlockPlants) {
      const int p1 = std::min(plants, p0 + Evaluator::kBlockPlants);
      for (int p = p0; p < p1; ++p) {
        const int j = g * plants + p;
        if (!jet_plants.empty() && jet_plants[p]) {
          items.push_back({static_cast<int>(order.size()), 1, true});
          order.push_back(j);
          continue;
        }
        batch.push_back(j);
        if (batch.size() == width) flush();
      }
      flush();
      block_job.push_back(g * plants + p1);
      block_item.push_back(static_cast<int>(items.size()));
    }
    first_block.push_back(blocks());
  }
  for (auto* v : {&order, &block_job, &block_item}) v->shrink_to_fit();
  items.shrink_to_fit();
}

Share Plan::share(int rank) const {
  const long nb = blocks(), nr = cluster::size();
  Share s;
  s.first = rank_first.empty() ? static_cast<int>(nb * rank / nr) : rank_first[rank];
  s.last = rank_first.empty() ? static_cast<int>(nb * (rank + 1) / nr) : rank_first[rank + 1];
  s.first_job = block_job[s.first];
  s.last_job = block_job[s.last];
  return s;
}

void Plan::balance(const std::vector<double>& seconds) const {
  const int nr = cluster::size();
  SLTUNE_DEMAND(static_cast<int>(seconds.size()) == blocks());
  double total = 0;
  for (double t : seconds) total += t;
  rank_first.clear();
  if (!(total > 0)) return;
  rank_first.push_back(0);
  double before = 0;  // the weight of the blocks before b
  for (int b = 0; b < blocks() && static_cast<int>(rank_first.size()) < nr; ++b) {
    // Rank r starts at the first block whose centre lies past r / nr of the weight.
    while (static_cast<int>(rank_first.size()) < nr &&
           before + 0.5 * seconds[b] >= total * static_cast<double>(rank_first.size()) / nr)
      rank_first.push_back(b);
    before += seconds[b];
  }
  while (static_cast<int>(rank_first.size()) <= nr) rank_first.push_back(blocks());
}

RolloutInputs::RolloutInputs(const sim::Problem& problem_in, std::vector<PlantSample> plants_in)
    : problem(problem_in), plants(std::move(plants_in)) {
  const sim::SimSettings& set = problem.settings;
  for (const auto& c : problem.cases) {
    double rate = 0;  // the fastest plant mode of the set
    if (set.substeps == 0) {
      rate = sim::stiffness(problem.truth, c, set, sim::Mode::kSampled).rate;
      for (const PlantSample& p : plants)
        rate = std::max(rate, sim::stiffness(p.plant, c, set, sim::Mode::kSampled).rate);
    }
    for (const sim::Mode mode : {sim::Mode::kContinuous, sim::Mode::kSampled}) {
      const int n = set.substeps > 0 ? set.substeps
                                     : sim::substeps_for(sim::with_mode({rate}, c, mode).rate, set.step);
      if (mode == sim::Mode::kContinuous || grids.back().substeps != n)
        grids.push_back(sim::make_grid(c, set, n));
      grid_of.push_back(static_cast<int>(grids.size()) - 1);
    }
  }
  scaled = std::any_of(plants.begin(), plants.end(),
                       [](const PlantSample& p) { return p.disturbance_scale != 1.0; });
}

}  // namespace sltune::eval::detail

#include "plan.hpp"

#include <algorithm>

#include "sltune/eval/cluster.hpp"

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
  s.first = static_cast<int>(nb * rank / nr);
  s.last = static_cast<int>(nb * (rank + 1) / nr);
  s.first_job = block_job[s.first];
  s.last_job = block_job[s.last];
  return s;
}

RolloutInputs::RolloutInputs(const sim::Problem& problem_in, std::vector<PlantSample> plants_in)
    : problem(problem_in), plants(std::move(plants_in)) {
  for (const auto& c : problem.cases) grids.push_back(sim::make_grid(c, problem.settings));
  scaled = std::any_of(plants.begin(), plants.end(),
                       [](const PlantSample& p) { return p.disturbance_scale != 1.0; });
}

}  // namespace sltune::eval::detail

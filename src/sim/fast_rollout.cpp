// The fast rollout (sltune/sim/fast_rollout.hpp): the case grids, and the instantiations for the
// closed-form plants (the URDF trees: the files generated from urdf_instances.cpp.in).
#include "fast_rollout_impl.hpp"

namespace sltune::sim {

void build_grid(const Scenario& sc, const SimSettings& set, CaseGrid& g) {
  const int n = static_cast<int>(sc.reference.size()), points = 2 * set.steps + 1;
  constexpr int W = Lanes<Batch>::kWidth;
  g.dof = n;
  g.t.resize(points);
  g.r.resize(static_cast<size_t>(points) * n);
  g.rd.resize(g.r.size());
  g.rdd.resize(g.r.size());
  for (int p = 0; p < points; ++p) {
    const int k = p / 2;
    g.t[p] = p % 2 == 0 ? k * set.step : k * set.step + 0.5 * set.step;  // as sim::rollout
  }
  // CoordReference::eval on W grid points at once (vector sin and cos).
  for (int first = 0; first < points; first += W) {
    alignas(64) double t[W], out[3][W];
    for (int l = 0; l < W; ++l) t[l] = g.t[std::min(first + l, points - 1)];
    const Batch tb = Batch::load_aligned(t);
    for (int i = 0; i < n; ++i) {
      const CoordReference& ref = sc.reference[i];
      Batch r(ref.offset), rd(0.0), rdd(0.0);
      for (const Sinusoid& s : ref.terms) {
        Batch sn, cs;
        sin_cos(Batch(s.omega * tb + s.phase), sn, cs);
        r += s.amplitude * sn;
        rd += s.amplitude * s.omega * cs;
        rdd -= s.amplitude * s.omega * s.omega * sn;
      }
      r.store_aligned(out[0]);
      rd.store_aligned(out[1]);
      rdd.store_aligned(out[2]);
      for (int l = 0; l < W && first + l < points; ++l) {
        const size_t at = static_cast<size_t>(first + l) * n + i;
        g.r[at] = out[0][l];
        g.rd[at] = out[1][l];
        g.rdd[at] = out[2][l];
      }
    }
  }
}

CaseGrid make_grid(const Scenario& sc, const SimSettings& set) {
  CaseGrid g;
  build_grid(sc, set, g);
  return g;
}

int batch_width() { return Lanes<Batch>::kWidth; }
static_assert(Lanes<Batch>::kWidth <= kMaxBatchWidth);

#define SLTUNE_FAST_INSTANTIATE(P) SLTUNE_FAST_TEMPLATES(P, )
SLTUNE_CLOSED_FORM_PLANTS(SLTUNE_FAST_INSTANTIATE)

}  // namespace sltune::sim

// The fast rollout (sltune/sim/fast_rollout.hpp): the case grids, and the instantiations for the
// closed-form plants (the URDF trees: the files generated from urdf_instances.cpp.in).
#include "fast_rollout_impl.hpp"

namespace sltune::sim {

void build_grid(const Scenario& sc, const SimSettings& set, CaseGrid& g, int substeps) {
  SLTUNE_DEMAND(substeps >= 1 && static_cast<double>(set.steps) * substeps < 1e9);
  const int n = static_cast<int>(sc.reference.size()), points = 2 * set.steps * substeps + 1;
  constexpr int W = Lanes<Batch>::kWidth;
  g.dof = n;
  g.substeps = substeps;
  g.t.resize(points);
  g.r.resize(static_cast<size_t>(points) * n);
  g.rd.resize(g.r.size());
  g.rdd.resize(g.r.size());
  const double hs = set.step / substeps;
  for (int p = 0; p < points; ++p) {  // the times of sim::rollout
    const int k = p / (2 * substeps), j = (p / 2) % substeps;
    // k h + (j [+ 1/2]) hs with one rounding, as the compiler's FMA contraction of sim::rollout's
    // t_k + h/2 gives it (and std::fma without FMA hardware).
    g.t[p] = p % 2 == 0 && j == 0 ? k * set.step : std::fma(k, set.step, (j + 0.5 * (p % 2)) * hs);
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
  for (int i = 0; i < n; ++i) {  // paths, as CoordReference::eval adds them
    const Path& path = sc.reference[i].path;
    if (path.t.empty()) continue;
    for (int p = 0; p < points; ++p) {
      const size_t at = static_cast<size_t>(p) * n + i;
      double r, rd, rdd;
      path.eval(g.t[p], r, rd, rdd);
      g.r[at] += r;
      g.rd[at] += rd;
      g.rdd[at] += rdd;
    }
  }
}

CaseGrid make_grid(const Scenario& sc, const SimSettings& set, int substeps) {
  CaseGrid g;
  build_grid(sc, set, g, substeps);
  return g;
}

int batch_width() { return Lanes<Batch>::kWidth; }
static_assert(Lanes<Batch>::kWidth <= kMaxBatchWidth);

#define SLTUNE_FAST_INSTANTIATE(P) SLTUNE_FAST_TEMPLATES(P, )
SLTUNE_CLOSED_FORM_PLANTS(SLTUNE_FAST_INSTANTIATE)

}  // namespace sltune::sim

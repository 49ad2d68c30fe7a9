#include "sltune/tune/design_space.hpp"

#include <algorithm>
#include <cmath>

namespace sltune::tune {

std::vector<int> DesignSpace::free() const {
  std::vector<int> f;
  for (int k = 0; k < kSize; ++k)
    if (!p[k].fixed) f.push_back(k);
  return f;
}

std::vector<double> DesignSpace::to_x(const control::Design<double>& d) const {
  std::vector<double> x;
  for (int k : free()) x.push_back(p[k].log ? std::log(d[k]) : d[k]);
  return x;
}

control::Design<double> DesignSpace::from_x(const double* x) const {
  control::Design<double> d = start;
  const std::vector<int> f = free();
  for (size_t j = 0; j < f.size(); ++j) d[f[j]] = p[f[j]].log ? std::exp(x[j]) : x[j];
  return d;
}

std::vector<double> DesignSpace::lower() const {
  std::vector<double> b;
  for (int k : free()) b.push_back(p[k].log ? std::log(p[k].lo) : p[k].lo);
  return b;
}

std::vector<double> DesignSpace::upper() const {
  std::vector<double> b;
  for (int k : free()) b.push_back(p[k].log ? std::log(p[k].hi) : p[k].hi);
  return b;
}

double DesignSpace::dvalue_dx(int j, const control::Design<double>& d) const {
  const int k = free()[j];
  return p[k].log ? d[k] : 1.0;
}

control::Design<double> DesignSpace::project(control::Design<double> d) const {
  for (int k = 0; k < kSize; ++k) d[k] = p[k].fixed ? p[k].value : std::clamp(d[k], p[k].lo, p[k].hi);
  return d;
}

bool DesignSpace::contains(const control::Design<double>& d) const {
  for (int k : free())
    if (d[k] < p[k].lo * (1 - 1e-12) || d[k] > p[k].hi * (1 + 1e-12)) return false;
  return true;
}

double DesignSpace::max_condition21_margin() const {
  // margin = k1 k2 + alpha_d (k1 + k2 k2d - k1d) + alpha_d^2 k2d: increasing in k1, k2, k2d,
  // decreasing in k1d and convex in alpha_d, so the maximum is at a corner in alpha_d.
  auto lo = [&](int k) { return p[k].fixed ? p[k].value : p[k].lo; };
  auto hi = [&](int k) { return p[k].fixed ? p[k].value : p[k].hi; };
  control::Design<double> d = start;
  d.k1d = lo(0);
  d.k2d = hi(1);
  double best = -INFINITY;
  for (double ad : {lo(4), hi(4)}) {
    d.alpha_d = ad;
    best = std::max(best, control::condition21_margin(d, hi(5), hi(6)));
  }
  return best;
}

}  // namespace sltune::tune

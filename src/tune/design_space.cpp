#include "sltune/tune/design_space.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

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

std::string DesignSpace::order_error(int k) const {
  return p[k].hi >= p[k].lo ? "" : "expected max >= min";
}

std::string DesignSpace::lower_bound_error(int k) const {
  const bool rate = is_rate(k);
  if (p[k].log && !(p[k].lo > 0)) return "a log-scaled parameter needs min > 0";
  if (!(rate ? p[k].lo >= 0 : p[k].lo > 0))
    return rate ? "expected min >= 0 for a learning rate" : "expected min > 0 for a gain";
  return "";
}

Condition21Slice condition21_slice(const DesignSpace& space, const control::Design<double>& at,
                                   int n) {
  auto range = [&](int k) {
    const ParamSpace& p = space.p[k];
    const double v = at[k];
    if (p.fixed) return v > 0 ? std::pair{v / 10, v * 10} : std::pair{1e-3, 1.0};
    return std::pair{p.lo > 0 ? p.lo : p.hi * 1e-3, p.hi};
  };
  const auto [alo, ahi] = range(4);
  const auto [klo, khi] = range(0);
  Condition21Slice s;
  for (int i = 0; i < n; ++i) {
    s.alpha_d.push_back(alo * std::pow(ahi / alo, i / (n - 1.0)));
    s.k1d.push_back(klo * std::pow(khi / klo, i / (n - 1.0)));
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      control::Design<double> d = at;
      d.alpha_d = s.alpha_d[i];
      d.k1d = s.k1d[j];
      s.margin.push_back(control::condition21_margin(d, d.k1_0, d.k2_0));
    }
  return s;
}

}  // namespace sltune::tune

// The paths of task references (sltune/sim/scenario.hpp): quintic segments through waypoints or
// samples with velocities and accelerations, and the cubic spline through positions alone.
#include <cstddef>

#include "sltune/error.hpp"
#include "sltune/sim/scenario.hpp"

namespace sltune::sim {

Path quintic_path(const std::vector<double>& t, const std::vector<double>& y,
                  const std::vector<double>& v, const std::vector<double>& a) {
  const size_t n = t.size();
  SLTUNE_DEMAND(n >= 1 && y.size() == n && v.size() == n && a.size() == n);
  Path p;
  p.t = t;
  for (size_t i = 0; i + 1 < n; ++i)
    p.c.push_back(Path::quintic({y[i], v[i], a[i]}, {y[i + 1], v[i + 1], a[i + 1]}, t[i + 1] - t[i]));
  p.end = {y[n - 1], v[n - 1], a[n - 1]};
  return p;
}

Path spline_path(const std::vector<double>& t, const std::vector<double>& y) {
  const size_t n = t.size();
  SLTUNE_DEMAND(n >= 2 && y.size() == n);
  std::vector<double> h(n - 1), M(n, 0.0);  // M: the second derivative at the knots
  for (size_t i = 0; i + 1 < n; ++i) h[i] = t[i + 1] - t[i];
  auto slope = [&](size_t i) { return (y[i + 1] - y[i]) / h[i]; };
  if (n == 3) {  // one parabola
    M.assign(3, 6 * (slope(1) - slope(0)) / (3 * (h[0] + h[1])));
  } else if (n >= 4) {
    // Rows i = 1..n-2: h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1] = 6 (slope(i) -
    // slope(i-1)), with M[0] and M[n-1] eliminated by the not-a-knot conditions (M''' continuous
    // at t[1] and t[n-2]): M[0] = ((h0 + h1) M[1] - h0 M[2]) / h1, and alike at the end.
    const size_t m = n - 2;
    std::vector<double> lo(m), di(m), up(m), rhs(m);
    for (size_t r = 0; r < m; ++r) {
      const size_t i = r + 1;
      lo[r] = h[i - 1];
      di[r] = 2 * (h[i - 1] + h[i]);
      up[r] = h[i];
      rhs[r] = 6 * (slope(i) - slope(i - 1));
    }
    const double h0 = h[0], h1 = h[1], hb = h[n - 2], ha = h[n - 3];
    di[0] += h0 * (h0 + h1) / h1;
    up[0] -= h0 * h0 / h1;
    di[m - 1] += hb * (ha + hb) / ha;
    lo[m - 1] -= hb * hb / ha;
    for (size_t r = 1; r < m; ++r) {  // Thomas: forward elimination, then back substitution
      const double w = lo[r] / di[r - 1];
      di[r] -= w * up[r - 1];
      rhs[r] -= w * rhs[r - 1];
    }
    M[m] = rhs[m - 1] / di[m - 1];
    for (size_t r = m - 1; r-- > 0;) M[r + 1] = (rhs[r] - up[r] * M[r + 2]) / di[r];
    M[0] = ((h0 + h1) * M[1] - h0 * M[2]) / h1;
    M[n - 1] = ((ha + hb) * M[n - 2] - hb * M[n - 3]) / ha;
  }
  Path p;
  p.t = t;
  for (size_t i = 0; i + 1 < n; ++i)
    p.c.push_back({y[i], slope(i) - h[i] * (2 * M[i] + M[i + 1]) / 6, 0.5 * M[i],
                   (M[i + 1] - M[i]) / (6 * h[i]), 0.0, 0.0});
  const std::array<double, 6>& last = p.c.back();
  const double hl = h[n - 2];
  p.end = {y[n - 1], last[1] + hl * (2 * last[2] + 3 * hl * last[3]), M[n - 1]};
  return p;
}

}  // namespace sltune::sim

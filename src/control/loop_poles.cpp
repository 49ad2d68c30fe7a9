#include "sltune/control/loop_poles.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

namespace sltune::control {
namespace {

/// The roots of p (degree n, p[n] != 0) as the eigenvalues of its companion matrix.
std::vector<std::complex<double>> roots(const LoopPolynomial<double>& poly) {
  const int n = poly.degree;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  for (int i = 0; i < n; ++i) C(i, n - 1) = -poly.p[i] / poly.p[n];
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(C, false).eigenvalues();
  return {ev.data(), ev.data() + n};
}

/// The poles s (each pair once), slowest first.
std::vector<LoopPole> poles(const std::vector<std::complex<double>>& s) {
  std::vector<LoopPole> out;
  for (const std::complex<double>& x : s) {
    if (x.imag() < -1e-12 * std::abs(x)) continue;  // the pair's other one
    const double w = std::abs(x);
    out.push_back({w / (2 * std::numbers::pi), std::isfinite(w) && w > 0 ? -x.real() / w : 1.0,
                   x.imag() > 1e-12 * std::abs(x)});
  }
  std::sort(out.begin(), out.end(),
            [](const LoopPole& a, const LoopPole& b) { return a.hz < b.hz; });
  return out;
}

}  // namespace

OwnRoot fastest_own_root(const LoopPolynomial<double>& p, bool learning) {
  std::vector<std::complex<double>> z = roots(p);
  std::sort(z.begin(), z.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return std::abs(std::log(a)) < std::abs(std::log(b));
  });
  const std::complex<double> r = z[learning ? 2 : 1];
  std::complex<double> slope = 0, rj = 1;
  for (int j = 1; j <= p.degree; ++j, rj *= r) slope += static_cast<double>(j) * p.p[j] * rj;
  return {r, slope};
}

int own_poles(const std::vector<LoopPole>& poles, bool learning) {
  int n = 0, count = 0;
  while (n < static_cast<int>(poles.size()) && count < (learning ? 3 : 2))
    count += poles[n++].pair ? 2 : 1;
  return n;
}

std::vector<LoopPole> continuous_poles(const Design<double>& d, double k1, double k2) {
  // bandwidth_polynomial at W = 1 is the polynomial in s itself.
  return poles(roots(bandwidth_polynomial(d.alpha_d, d.k1d, d.k2d, k1, k2, 1.0, d.alpha_d != 0)));
}

std::vector<LoopPole> sampled_poles(const Design<double>& d, double k1, double k2, double h,
                                    int delay) {
  std::vector<std::complex<double>> s;
  for (const std::complex<double>& z :
       roots(delayed_loop(d.alpha_d, d.k1d, d.k2d, k1, k2, h, 1.0, delay, d.alpha_d != 0)))
    s.push_back(std::abs(z) > 0 ? std::log(z) / h
                                : std::complex<double>(-std::numeric_limits<double>::infinity()));
  return poles(s);
}

}  // namespace sltune::control

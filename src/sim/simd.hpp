// Internal: SIMD batches of doubles (xsimd) as a scalar type of the templated plant, controller
// and rollout code, one plant per lane: Batch, the widest vectors this build targets, and
// Narrow, two lanes, for a single plant (its vector sin/cos is inlined and far quicker than
// libm's, and Eigen, seeing a plain scalar, does not split 3-vectors into 2 + 1 packets).
// Lane-wise operations specialise sim::Lanes.
#pragma once

#include <Eigen/Core>
#include <xsimd/xsimd.hpp>

#include "sltune/scalar.hpp"
#include "rollout_stats.hpp"

namespace sltune::sim {
using Batch = xsimd::batch<double>;
using Narrow = xsimd::make_sized_batch_t<double, 2>;
}  // namespace sltune::sim

namespace Eigen {
template <class A>
struct NumTraits<xsimd::batch<double, A>> : GenericNumTraits<double> {
  using Real = xsimd::batch<double, A>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
};
template <class A, typename Op>
struct ScalarBinaryOpTraits<xsimd::batch<double, A>, double, Op> {
  using ReturnType = xsimd::batch<double, A>;
};
template <class A, typename Op>
struct ScalarBinaryOpTraits<double, xsimd::batch<double, A>, Op> {
  using ReturnType = xsimd::batch<double, A>;
};
}  // namespace Eigen

namespace sltune {

template <class A>
struct SinCos<xsimd::batch<double, A>> {
  static void eval(const xsimd::batch<double, A>& x, xsimd::batch<double, A>& s,
                   xsimd::batch<double, A>& c) {
    const auto sc = xsimd::sincos(x);
    s = sc.first;
    c = sc.second;
  }
};

namespace sim {

template <class A>
struct Lanes<xsimd::batch<double, A>> {
  using T = xsimd::batch<double, A>;
  using Mask = xsimd::batch_bool<double, A>;
  using Scalar = double;
  static constexpr int kWidth = static_cast<int>(T::size);
  static T select(const Mask& m, const T& a, const T& b) { return xsimd::select(m, a, b); }
  static T max(const T& a, const T& b) { return xsimd::select(a < b, b, a); }  // as std::max
  static T min(const T& a, const T& b) { return xsimd::select(b < a, b, a); }  // as std::min
  static T abs(const T& a) { return xsimd::abs(a); }
  static Mask greater(const T& a, const T& b) { return a > b; }
  static Mask both(const Mask& a, const Mask& b) { return a & b; }
  static Mask either(const Mask& a, const Mask& b) { return a | b; }
  static Mask but_not(const Mask& a, const Mask& b) { return a & ~b; }
  static bool any(const Mask& m) { return xsimd::any(m); }
  static bool all(const Mask& m) { return xsimd::all(m); }
  static bool lane(const Mask& m, int l) { return m.get(static_cast<std::size_t>(l)); }
  static Mask ok(const T& x, bool bounded, double bound) {
    return bounded ? Mask(xsimd::abs(x) <= T(bound)) : Mask(xsimd::isfinite(x));
  }
  static Scalar get(const T& x, int l) { return x.get(static_cast<std::size_t>(l)); }
  static T from(const double* v) { return T::load_unaligned(v); }  ///< lane l = v[l]
};

}  // namespace sim
}  // namespace sltune

// A struct's values through a cluster::Buffer, both ways from one list of its fields: a type
// takes part by a `fields(s, f)` that calls f on each member in order (for `s` const when
// packing, non-const when unpacking), so the two directions cannot drift apart. Internal to
// the library (src/eval, and src/tune's shared log: #include "eval/transport.hpp").
#pragma once

#include <ceres/jet.h>

#include <concepts>
#include <type_traits>
#include <vector>

#include "sltune/eval/cluster.hpp"
#include "sltune/scalar.hpp"

namespace sltune::eval::detail {

/// `S` is `X` or `const X`: what a fields(S&, F&&) of X accepts.
template <class S, class X>
concept FieldsOf = std::same_as<std::remove_const_t<S>, X>;

/// Appends values to a buffer; a Jet's derivative part only with `derivatives`.
struct Writer {
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void operator()(const T& x) { b.put(x); }
  template <int N>
  void operator()(const ceres::Jet<double, N>& x) {
    b.put(x.a);
    if (derivatives) b.put_array(x.v.data(), N);
  }
  template <class T>
  void operator()(const VecX<T>& v) {
    b.put(v.size());
    for (int i = 0; i < v.size(); ++i) (*this)(v(i));
  }
  template <class T>
  void operator()(const std::vector<T>& v) {
    b.put(v.size());
    for (const T& x : v) (*this)(x);
  }
  template <class S>
  requires requires(const S& s, Writer& w) { fields(s, w); }
  void operator()(const S& s) { fields(s, *this); }

  cluster::Buffer& b;
  bool derivatives = false;
};

/// Reads back what a Writer with the same `derivatives` appended.
struct Reader {
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void operator()(T& x) { x = b.get<T>(); }
  template <int N>
  void operator()(ceres::Jet<double, N>& x) {
    x = ceres::Jet<double, N>(b.get<double>());
    if (derivatives) b.get_array(x.v.data(), N);
  }
  template <class T>
  void operator()(VecX<T>& v) {
    v.resize(b.get<Eigen::Index>());
    for (int i = 0; i < v.size(); ++i) (*this)(v(i));
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    v.resize(b.get<size_t>());
    for (T& x : v) (*this)(x);
  }
  template <class S>
  requires requires(S& s, Reader& r) { fields(s, r); }
  void operator()(S& s) { fields(s, *this); }

  cluster::Buffer& b;
  bool derivatives = false;
};

template <class S>
void pack(cluster::Buffer& b, const S& s, bool derivatives = false) {
  Writer{b, derivatives}(s);
}

template <class S>
S unpack(cluster::Buffer& b, bool derivatives = false) {
  S s;
  Reader{b, derivatives}(s);
  return s;
}

}  // namespace sltune::eval::detail

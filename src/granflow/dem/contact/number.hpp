#pragma once
// The number types a contact law runs on: `double` (one contact) and the lane vectors of
// contact_lanes.hpp (four or eight contacts, one per lane). A law is written once as a template
// on the number type T and calls only what every number type provides: + − × ÷, comparisons
// written as Math<T>'s gt, lt, le and either (a bool for double, a lane mask for lanes), and
// Math<T>'s sqrt, abs, select and choose. The lanes' comparisons and selects are functions of
// the lane target: GCC lowers a vector operation for the target of the function it is written
// in, and the laws have none (an AVX-512 comparison in one would become eight scalar ones). With
// `-ffp-contract=off` the same source line is the same IEEE operations in every lane as for a
// double, so the two back ends agree bit for bit (tests/dem/test_contact_lanes.cpp).
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "granflow/core/vec.hpp"
#include "granflow/dem/contact/rot_ops.hpp"

namespace granflow::dem {

/// sqrt, abs, select and choose for the number type T (specialised for double here and for
/// each lane type in contact_lanes.inc).
template <class T>
struct Math;

template <>
struct Math<double> {
  using Mask = bool;
  static constexpr bool mask(bool b) { return b; }
  GRANFLOW_DEM_INLINE static double sqrt(double a) { return sqrt_ieee(a); }
  GRANFLOW_DEM_INLINE static double abs(double a) { return std::abs(a); }
  GRANFLOW_DEM_INLINE static bool gt(double a, double b) { return a > b; }
  GRANFLOW_DEM_INLINE static bool lt(double a, double b) { return a < b; }
  GRANFLOW_DEM_INLINE static bool le(double a, double b) { return a <= b; }
  GRANFLOW_DEM_INLINE static bool either(bool a, bool b) { return a || b; }
  /// m ? a : b of two computed values.
  template <class V>
  GRANFLOW_DEM_INLINE static V select(bool m, const V& a, const V& b) {
    return m ? a : b;
  }
  /// m ? a() : b(), evaluating only the side taken (lanes evaluate both and select).
  template <class A, class B>
  GRANFLOW_DEM_INLINE static auto choose(bool m, A&& a, B&& b) {
    return m ? a() : b();
  }
};

/// A D-vector of T with the operations of core/vec.hpp's Vec in the same order (dot from
/// 0 +, a scalar factor applied per component), for lane types; VecOf<double, D> is Vec<D>.
template <class T, int D>
struct LaneVec {
  T c[D]{};

  constexpr T& operator[](std::size_t i) { return c[i]; }
  constexpr const T& operator[](std::size_t i) const { return c[i]; }
  constexpr LaneVec& operator+=(const LaneVec& o) {
    for (int k = 0; k < D; ++k) c[k] += o.c[k];
    return *this;
  }
  constexpr LaneVec& operator-=(const LaneVec& o) {
    for (int k = 0; k < D; ++k) c[k] -= o.c[k];
    return *this;
  }
  constexpr LaneVec& operator*=(const T& s) {
    for (int k = 0; k < D; ++k) c[k] *= s;
    return *this;
  }
  friend constexpr LaneVec operator+(LaneVec a, const LaneVec& b) { return a += b; }
  friend constexpr LaneVec operator-(LaneVec a, const LaneVec& b) { return a -= b; }
  friend constexpr LaneVec operator*(LaneVec a, const T& s) { return a *= s; }
  friend constexpr LaneVec operator*(const T& s, LaneVec a) { return a *= s; }
  friend constexpr LaneVec operator*(LaneVec a, double s) {  // the same s in every lane
    for (int k = 0; k < D; ++k) a.c[k] *= s;
    return a;
  }
  friend constexpr LaneVec operator-(LaneVec a) { return a *= T{} - 1.0; }
  friend constexpr T dot(const LaneVec& a, const LaneVec& b) {
    T s{};
    for (int k = 0; k < D; ++k) s += a[k] * b[k];
    return s;
  }
  friend constexpr T norm2(const LaneVec& a) { return dot(a, a); }
};

template <class T>
constexpr LaneVec<T, 3> cross(const LaneVec<T, 3>& a, const LaneVec<T, 3>& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
template <class T>
constexpr T cross(const LaneVec<T, 2>& a, const LaneVec<T, 2>& b) {
  return a[0] * b[1] - a[1] * b[0];
}
/// ω ẑ × a for an out-of-plane rotation rate ω in 2D, as core/vec.hpp's cross(double, Vec2).
template <class T>
constexpr LaneVec<T, 2> cross(const T& w, const LaneVec<T, 2>& a) {
  return {{-w * a[1], w * a[0]}};
}

template <class T, int D>
struct VecType {
  using type = LaneVec<T, D>;
};
template <int D>
struct VecType<double, D> {
  using type = Vec<D>;
};
/// A D-vector of T: Vec<D> for double, LaneVec<T, D> for lanes.
template <class T, int D>
using VecOf = typename VecType<T, D>::type;
/// The rotation type of dimension D with components T: T about z in 2D, a 3-vector in 3D.
template <class T, int D>
using RotOf = std::conditional_t<D == 2, T, VecOf<T, 3>>;

/// Per-contact history: tangential spring ξ and rolling spring torque M_k.
template <class T, int D>
struct HistoryOf {
  VecOf<T, D> xi{};
  RotOf<T, D> mk{};
};
template <int D>
using ContactHistory = HistoryOf<double, D>;

/// |a| of a rotation value: |a| in 2D, √(a·a) in 3D.
template <class T, class R>
GRANFLOW_DEM_INLINE T rot_norm_of(const R& a) {
  if constexpr (std::is_same_v<R, T>)
    return Math<T>::abs(a);
  else
    return Math<T>::sqrt(dot(a, a));
}

/// The part of ω that is not a spin about the normal n (all of it in 2D, where ω is about z
/// and n lies in the plane).
template <class R, class V>
GRANFLOW_DEM_INLINE R tangent_part_of(const R& w, const V& n) {
  if constexpr (std::is_same_v<R, V>)
    return w - dot(w, n) * n;
  else
    return w;
}

/// The component-wise select of two vectors or rotations, for lane masks.
template <class M, class T, int D>
GRANFLOW_DEM_INLINE LaneVec<T, D> select_lanes(const M& m, const LaneVec<T, D>& a,
                                               const LaneVec<T, D>& b) {
  LaneVec<T, D> r;
  for (int k = 0; k < D; ++k) r[k] = m ? a[k] : b[k];
  return r;
}
template <class M, class T>
GRANFLOW_DEM_INLINE T select_lanes(const M& m, const T& a, const T& b) {
  return m ? a : b;
}

}  // namespace granflow::dem

#pragma once
// Small fixed-size vectors for D = 2 and 3, and the rotation type of each dimension.
#include <array>
#include <cmath>
#include <cstddef>

namespace granflow {

template <int D>
struct Vec {
  std::array<double, D> c{};

  constexpr double& operator[](std::size_t i) { return c[i]; }
  constexpr double operator[](std::size_t i) const { return c[i]; }

  constexpr Vec& operator+=(const Vec& o) {
    for (int k = 0; k < D; ++k) c[k] += o.c[k];
    return *this;
  }
  constexpr Vec& operator-=(const Vec& o) {
    for (int k = 0; k < D; ++k) c[k] -= o.c[k];
    return *this;
  }
  constexpr Vec& operator*=(double s) {
    for (int k = 0; k < D; ++k) c[k] *= s;
    return *this;
  }
  friend constexpr Vec operator+(Vec a, const Vec& b) { return a += b; }
  friend constexpr Vec operator-(Vec a, const Vec& b) { return a -= b; }
  friend constexpr Vec operator*(Vec a, double s) { return a *= s; }
  friend constexpr Vec operator*(double s, Vec a) { return a *= s; }
  friend constexpr Vec operator/(Vec a, double s) { return a *= (1.0 / s); }
  friend constexpr Vec operator-(Vec a) { return a *= -1.0; }
  friend constexpr bool operator==(const Vec&, const Vec&) = default;
};

using Vec2 = Vec<2>;
using Vec3 = Vec<3>;

template <int D>
constexpr double dot(const Vec<D>& a, const Vec<D>& b) {
  double s = 0.0;
  for (int k = 0; k < D; ++k) s += a[k] * b[k];
  return s;
}
template <int D>
inline double norm(const Vec<D>& a) {
  return std::sqrt(dot(a, a));
}
template <int D>
constexpr double norm2(const Vec<D>& a) {
  return dot(a, a);
}

constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
/// z-component of the 2D cross product a × b.
constexpr double cross(const Vec2& a, const Vec2& b) {
  return a[0] * b[1] - a[1] * b[0];
}
/// ω ẑ × a for a scalar (out-of-plane) rotation rate ω in 2D: ω (−a_y, a_x).
constexpr Vec2 cross(double w, const Vec2& a) {
  return {{-w * a[1], w * a[0]}};
}
/// a × (f ẑ) is not needed; torque of a 2D force is the scalar cross(a, f).

/// The rotation (angular velocity, torque) type: a scalar about z in 2D, a vector in 3D.
template <int D>
struct RotationType;
template <>
struct RotationType<2> {
  using type = double;
};
template <>
struct RotationType<3> {
  using type = Vec3;
};
template <int D>
using Rot = typename RotationType<D>::type;

/// Embeds a D-vector in 3D (z = 0 in 2D) for output.
template <int D>
constexpr std::array<double, 3> to3(const Vec<D>& a) {
  if constexpr (D == 2)
    return {a[0], a[1], 0.0};
  else
    return {a[0], a[1], a[2]};
}

}  // namespace granflow

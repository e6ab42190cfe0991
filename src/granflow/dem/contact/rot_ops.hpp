#pragma once
// Operations on the rotation type Rot<D> (scalar about z in 2D, vector in 3D) that let one
// contact kernel serve both dimensions.
#include <cmath>

#include "granflow/core/vec.hpp"

/// Contact kernels are forced inline into the pair loop (GCC otherwise keeps them as calls).
#define GRANFLOW_DEM_INLINE [[gnu::always_inline]] inline

namespace granflow::dem {

inline double rot_norm(double a) {
  return std::abs(a);
}
inline double rot_norm(const Vec3& a) {
  return norm(a);
}
inline double rot_dot(double a, double b) {
  return a * b;
}
inline double rot_dot(const Vec3& a, const Vec3& b) {
  return dot(a, b);
}

/// The part of a rotation rate that is not a spin about the contact normal. In 2D ω is about z
/// and the normal lies in the plane, so nothing is removed.
inline double tangent_part(double w, const Vec2&) {
  return w;
}
inline Vec3 tangent_part(const Vec3& w, const Vec3& n) {
  return w - dot(w, n) * n;
}

/// Rotation of a 2D/3D rotation value to a 3-vector (for output).
inline Vec3 rot_to3(double w) {
  return {{0.0, 0.0, w}};
}
inline Vec3 rot_to3(const Vec3& w) {
  return w;
}

}  // namespace granflow::dem

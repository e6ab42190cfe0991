#pragma once
// Operations on the rotation type Rot<D> (scalar about z in 2D, vector in 3D) that let one
// contact kernel serve both dimensions.
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "granflow/core/vec.hpp"

/// Contact kernels are forced inline into the pair loop (GCC otherwise keeps them as calls).
#define GRANFLOW_DEM_INLINE [[gnu::always_inline]] inline
#define GRANFLOW_DEM_INLINE_LAMBDA __attribute__((always_inline))

namespace granflow::dem {

/// √x, correctly rounded as std::sqrt (IEEE 754), but without the errno path that std::sqrt
/// keeps for x < 0 (a compare and a branch per call in the contact kernel; NaN either way).
[[gnu::always_inline]] inline double sqrt_ieee(double x) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_sqrt_sd(_mm_setzero_pd(), _mm_set_sd(x)));
#else
  return std::sqrt(x);
#endif
}

inline double rot_norm(double a) {
  return std::abs(a);
}
inline double rot_norm(const Vec3& a) {
  return norm(a);
}

/// Rotation of a 2D/3D rotation value to a 3-vector (for output).
inline Vec3 rot_to3(double w) {
  return {{0.0, 0.0, w}};
}
inline Vec3 rot_to3(const Vec3& w) {
  return w;
}

}  // namespace granflow::dem

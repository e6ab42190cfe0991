#pragma once
// Pieces of the contact solves that the 2D and 3D contacts share (docs/dem.md "Shaped grains"):
// the midway-point Newton's stopping test, and the exit distances (after the midway point X,
// each grain's contact point is where the line X + t n leaves it, found by Newton's method along
// the line from a second-order start).
#include <algorithm>
#include <cmath>

#include "granflow/core/vec.hpp"

namespace granflow::dem {

/// The error a last midway-point Newton step may leave in X (in the solve's length unit) and
/// in λ (relative), as quadratic convergence estimates it (quadratic_done): such a
/// step is taken without evaluating the gauges after it.
inline constexpr double kStepTolerance = 1e-14;

/// The size of a midway-point Newton step (dx, dλ) for the convergence test: the larger of |dx|
/// in units of `scale` (the solve's length unit) and |dλ| relative to λ.
template <class V>
double relative_step_length(const V& dx, double dl, double lambda, double scale) {
  return std::max(norm(dx) / scale, std::abs(dl) / lambda);
}

/// Where the second-order model of G along the line x + t e, k + s t + q t²/2 (s = ∇G·e > 0,
/// q = eᵀ H e >= 0 for the convex gauge, both at x), reaches 1: the start of the exit-distance
/// Newton solve, written without cancellation. The error is of third order in the overlap, so
/// that one or two Newton steps finish the solve.
inline double quadratic_exit_estimate(double k, double s, double q) {
  const double rest = 1.0 - k;
  if (!(s > 0.0) || !(rest > 0.0)) return 0.0;
  return 2.0 * rest / (s + std::sqrt(s * s + 2.0 * std::max(q, 0.0) * rest));
}

/// Whether a Newton iteration converging quadratically may stop after a step of length `step`
/// that followed one of length `previous` (0: none): when the step itself is below `tolerance`,
/// or when the error it leaves, about C step² with C ≈ step / previous², is. The estimate of C
/// is trusted only once the steps are small (1e-6 of the size), where it holds.
inline bool quadratic_done(double step, double previous, double size, double tolerance) {
  if (step <= tolerance) return true;
  return previous > 0.0 && step <= 1e-6 * size &&
         step * step * step <= tolerance * previous * previous;
}

/// The root t >= 0 of φ along the line (φ convex and increasing there) by Newton's method from
/// t0: phi(t, slope) returns φ(t) and sets slope = φ'(t). Stops when the error left is below
/// 1e-14 of `scale` (quadratic_done), after 60 steps, or where the slope is not positive.
template <class Phi>
double exit_newton(double t0, double scale, Phi&& phi) {
  double t = t0, previous = 0.0;
  for (int it = 0; it < 60; ++it) {
    double slope = 0.0;
    const double value = phi(t, slope);
    if (!(slope > 0.0)) break;
    const double step = value / slope;
    t -= step;
    if (quadratic_done(std::abs(step), previous, scale, 1e-14 * scale)) break;
    previous = std::abs(step);
  }
  return std::max(t, 0.0);
}

}  // namespace granflow::dem

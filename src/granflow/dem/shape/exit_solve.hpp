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

/// λ > 0 as a pair's warm start keeps it: s = (λ − 1/λ)/2, odd under λ → 1/λ as the other
/// grain's view of the pair needs (warm_start_from_partner negates it), and turned back
/// (lambda_of_code) by a square root rather than the exp that log λ would need.
inline double lambda_code(double lambda) {
  return 0.5 * (lambda - 1.0 / lambda);
}
/// λ from its code s: s + √(s² + 1), written without cancellation for s < 0.
inline double lambda_of_code(double s) {
  const double root = std::sqrt(s * s + 1.0);
  return s >= 0.0 ? s + root : 1.0 / (root - s);
}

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

/// The root t >= 0 of φ along the line (φ convex and increasing there) by Newton's method:
/// one solve's state. Each step takes φ(t), φ'(t) and φ''(t) (0: unknown); the solve is done
/// when the error left is below 1e-14 of `scale`, by the curvature (a Newton step s leaves about
/// φ''/(2φ') s², trusted once s is below 1e-6 of the scale) or by quadratic_done; after 60
/// steps; or where the slope is not positive.
struct ExitNewton {
  double t, scale;
  double previous = 0.0;
  int steps = 0;
  bool done = false;
  ExitNewton(double t0, double size) : t(t0), scale(size) {}
  void take(double value, double slope, double curvature) {
    const double tolerance = 1e-14 * scale;
    if (!(slope > 0.0)) {
      done = true;
      return;
    }
    const double step = value / slope, size = std::abs(step);
    t -= step;
    done = ++steps == 60 ||
           (curvature > 0.0 && size <= 1e-6 * scale &&
            0.5 * curvature * size * size <= tolerance * slope) ||
           quadratic_done(size, previous, scale, tolerance);
    previous = size;
  }
  double root() const { return std::max(t, 0.0); }
};

/// A contact's two exit distances, solved side by side from ta and tb (replaced by the roots):
/// phi_a(t, slope, curvature) returns φ(t) and sets φ'(t) and φ''(t) (or leaves curvature 0),
/// likewise phi_b. Their evaluations are independent, so a step of both overlaps in the
/// processor's pipeline.
template <class PhiA, class PhiB>
void exit_newton_both(double& ta, double& tb, double scale, PhiA&& phi_a, PhiB&& phi_b) {
  ExitNewton a(ta, scale), b(tb, scale);
  while (!a.done || !b.done) {
    double sa = 0.0, ca = 0.0, sb = 0.0, cb = 0.0, va = 0.0, vb = 0.0;
    if (!a.done) va = phi_a(a.t, sa, ca);
    if (!b.done) vb = phi_b(b.t, sb, cb);
    if (!a.done) a.take(va, sa, ca);
    if (!b.done) b.take(vb, sb, cb);
  }
  ta = a.root();
  tb = b.root();
}

}  // namespace granflow::dem

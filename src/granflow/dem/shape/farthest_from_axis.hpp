#pragma once
// The point of a convex grain farthest from the z axis: the drum's contact point (docs/dem.md
// "Shaped grains"), for 2D sections and 3D superquadrics alike, from the grain's support point in
// the horizontal directions u(φ) = (cos φ, sin φ).
//
// The largest distance from the axis is the maximum over φ of H(φ) = max over the grain of
// u(φ)·p (the support function, about the axis, of the grain's shadow on the x–y plane). Its
// maximiser φ* gives the farthest point p* = the support point of u(φ*), and there
// H'(φ) = t(φ)·p = 0 with t = (−sin φ, cos φ): p* lies on its own radial line, the fixed point of
// "the support point in the direction of its own radius". That fixed point attracts only where
// it is a maximum of H (the iteration's rate is ρ_s / H, ρ_s the shadow's radius of curvature
// there, and H'' = ρ_s − H), and H may have several maxima: a face flatter than the drum touches
// it with both ends (a rod's flat section face, a long rod lying along the wall), and the middle
// of such a face is a minimum, where the plain iteration started on the centre's radius stays.
//
// So: H at 16 angles across the shadow's extent seen from the axis (the centre's angle ±
// atan(w / ρ_in), w the shadow's tangential half-width and ρ_in its nearest radial coordinate,
// from three support points; all of the circle when the shadow reaches the axis); from the best
// sample, the bracket between it and the neighbour that H' points to; in it, the root of H' by the
// Illinois variant of regula falsi, until |t·p| <= 1e-12 of the grain's smallest half-axis (the
// point's offset from the radial line of u) or the bracket is down to round-off, in at most 60
// iterations. A root is taken where H' falls through zero (checked a step of 1e-7 of the window
// to either side), and not below the best sample; a root where H' rises (a minimum between two
// maxima, the middle of a flat face) is stepped past, towards the bracket's end where H is larger.
// Where H' does not change sign across the bracket or the iteration does not converge, a
// golden-section search for the largest H between the best sample's neighbours takes over (a
// fallback, counted). Two equal maxima (a face exactly symmetric about the radius) go to the one
// nearer the best sample, the lower angle on a tie. Only the x–y part of the support point enters:
// where a whole edge along z is farthest (a rod along z with blocky ends), its z coordinate has no
// say in the iteration.
#include <algorithm>
#include <cmath>

#include "granflow/core/vec.hpp"

namespace granflow::dem {

/// What farthest_from_axis found.
struct AxisFarthest {
  Vec2 point{};         // the farthest point (x–y, about the axis)
  Vec2 direction{};     // u(φ*): the point is the support point in this direction
  double distance = 0;  // |point|
  int iterations = 0;   // regula falsi iterations
  bool fallback = false;
  bool finite = true;  // false: a non-finite support point (nothing found)
};

/// The farthest point from the z axis of a convex grain with centre `centre` (x–y) and smallest
/// half-axis `scale`; `support(u, p)` sets p to the grain's support point (x–y, about the axis)
/// in the horizontal unit direction u.
template <class Support>
AxisFarthest farthest_from_axis(const Vec2& centre, double scale, Support&& support) {
  constexpr int kSamples = 16;
  constexpr int kMaxIterations = 60;
  constexpr int kGoldenReductions = 100;
  constexpr double kEps = 2.220446049250313e-16;
  AxisFarthest r;
  auto direction = [](double phi) { return Vec2{{std::cos(phi), std::sin(phi)}}; };
  // H(φ) = u·p and H'(φ) = t·p at the support point p of u(φ).
  struct Eval {
    Vec2 u, p;
    double h, g;
  };
  auto eval = [&](double phi) {
    Eval e;
    e.u = direction(phi);
    support(e.u, e.p);
    e.h = dot(e.u, e.p);
    e.g = -e.u[1] * e.p[0] + e.u[0] * e.p[1];
    return e;
  };
  auto take = [&](const Eval& e) {
    r.point = e.p;
    r.direction = e.u;
    r.distance = norm(e.p);
  };

  // The shadow's angular extent seen from the axis: it lies within its tangential half-widths
  // of the centre's radius and beyond its inner radial extent.
  const double rc = norm(centre);
  const double phi_c = rc > 0.0 ? std::atan2(centre[1], centre[0]) : -0.5 * M_PI;
  const Vec2 uc = direction(phi_c), tc{{-uc[1], uc[0]}};
  Vec2 q;
  support(tc, q);
  double width = dot(tc, q);
  support(-1.0 * tc, q);
  width = std::max(width, -dot(tc, q));
  support(-1.0 * uc, q);
  const double inner = dot(uc, q);  // the shadow's nearest radial coordinate
  if (!std::isfinite(width) || !std::isfinite(inner)) {
    r.finite = false;
    return r;
  }
  const double half = inner > 0.0 ? std::min(M_PI, std::atan2(width, inner)) : M_PI;

  Eval sample[kSamples];
  int best = 0;
  for (int k = 0; k < kSamples; ++k) {
    sample[k] = eval(phi_c - half + 2.0 * half * k / (kSamples - 1));
    if (!std::isfinite(sample[k].h) || !std::isfinite(sample[k].g)) {
      r.finite = false;
      return r;
    }
    if (sample[k].h > sample[best].h) best = k;
  }
  take(sample[best]);
  const double tol = 1e-12 * scale;
  const double h_best = sample[best].h;
  if (std::abs(sample[best].g) <= tol) return r;

  // The bracket [a, b] with H'(a) > 0 > H'(b), and a root of H' in it where H' falls through
  // zero (a maximum): a root found where it rises (a minimum between two maxima) is stepped past,
  // towards the end where H is larger.
  const double probe = 1e-7 * half;  // a step off a root that H' crosses beyond its tolerance
  auto phi_of = [&](int k) { return phi_c - half + 2.0 * half * k / (kSamples - 1); };
  const int lo = sample[best].g > 0.0 ? best : best - 1;
  bool converged = false;
  if (lo >= 0 && lo + 1 < kSamples && sample[lo].g > 0.0 && sample[lo + 1].g < 0.0) {
    double a = phi_of(lo), b = phi_of(lo + 1);
    Eval ea = sample[lo], eb = sample[lo + 1];
    double ga = ea.g, gb = eb.g;  // Illinois: an end's value halved when the other end moves twice
    int side = 0;
    for (int it = 0; it < kMaxIterations; ++it) {
      const double x = std::clamp((a * gb - b * ga) / (gb - ga), a, b);
      const Eval ex = eval(x);
      ++r.iterations;
      if (!std::isfinite(ex.g)) break;
      if (x <= a || x >= b) {  // the bracket is down to round-off, about a maximum
        converged = ex.h >= h_best - 4.0 * kEps * std::abs(h_best);
        if (converged) take(ex);
        break;
      }
      if (std::abs(ex.g) <= tol) {
        const Eval left = eval(std::max(a, x - probe)), right = eval(std::min(b, x + probe));
        if (left.g > 0.0 && right.g < 0.0) {
          // Not below the best sample (but for the round-off of H: near a maximum H gains only
          // about (t·p)² / 2H on the sample).
          converged = ex.h >= h_best - 4.0 * kEps * std::abs(h_best);
          if (converged) take(ex);
          break;
        }
        if (ea.h >= eb.h && left.g < 0.0) {
          b = std::max(a, x - probe);
          eb = left;
          gb = left.g;
        } else if (right.g > 0.0) {
          a = std::min(b, x + probe);
          ea = right;
          ga = right.g;
        } else {
          break;
        }
        side = 0;
        continue;
      }
      if (ex.g > 0.0) {
        a = x;
        ea = ex;
        ga = ex.g;
        if (side == 1) gb *= 0.5;
        side = 1;
      } else {
        b = x;
        eb = ex;
        gb = ex.g;
        if (side == -1) ga *= 0.5;
        side = -1;
      }
    }
  }
  if (converged) return r;

  // The fallback: the largest H between the best sample's neighbours, by golden section.
  r.fallback = true;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = phi_of(std::max(best - 1, 0)), b = phi_of(std::min(best + 1, kSamples - 1));
  double x1 = b - golden * (b - a), x2 = a + golden * (b - a);
  Eval f1 = eval(x1), f2 = eval(x2);
  for (int it = 0; it < kGoldenReductions && b - a > 0.0; ++it) {
    if (f1.h < f2.h) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + golden * (b - a);
      f2 = eval(x2);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - golden * (b - a);
      f1 = eval(x1);
    }
  }
  const Eval& e = f1.h >= f2.h ? f1 : f2;
  if (std::isfinite(e.p[0]) && std::isfinite(e.p[1]) && e.h > h_best) take(e);
  return r;
}

}  // namespace granflow::dem

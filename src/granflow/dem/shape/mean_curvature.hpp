#pragma once
// The mean curvature of a grain's surface at a point of it, and the contact radius taken from it
// (dem.superquadric.contact_radius = "mean_curvature"; docs/dem.md "The contact radius").
//
// For the implicit surface G = 1 (G the gauge, with gradient g and Hessian H), the unit normal is
// n = g/|g| and the shape operator the tangential part of its derivative, (I − n nᵀ) H / |g|; the
// mean of its principal values, with the tangent space of dimension D − 1:
//   2D (a curve):   κ = tr((I − n nᵀ) H) / |g|       = (|g|² tr H − gᵀ H g) / |g|³,
//   3D (a surface): κ = tr((I − n nᵀ) H) / (2 |g|)   = (|g|² tr H − gᵀ H g) / (2 |g|³)
// (PHYSICS.md §1 Shaped grains, the 3D one; Goldman 2005, "Curvature formulas for implicit curves
// and surfaces", Comput. Aided Geom. Des. 22:632; the sign of an outward normal: 1/r on the circle
// and the sphere). The formula does not depend on which function of the surface is
// used (F → φ(F) adds φ'' g gᵀ to H, which the two terms cancel), and at a point p off the
// surface it gives the curvature of the level set through p, the grain scaled by G(p): times G(p)
// it is the surface's at p / G(p).
#include <algorithm>
#include <cmath>

#include "granflow/core/vec.hpp"
#include "granflow/dem/shape/superellipse.hpp"
#include "granflow/dem/shape/superquadric.hpp"

namespace granflow::dem {

/// The curvature of the section's boundary at p (body frame; a/b² at (a, 0) of the ellipse).
inline double mean_curvature(const Superellipse& s, const Vec2& p) {
  double G;
  Vec2 g;
  Sym2 H;
  s.gauge(p, G, g, H);
  const double g2 = g[0] * g[0] + g[1] * g[1];
  // |g|² tr H − gᵀ H g in two dimensions.
  const double num = g[1] * g[1] * H.xx - 2.0 * g[0] * g[1] * H.xy + g[0] * g[0] * H.yy;
  return G * num / (g2 * std::sqrt(g2));
}

/// The mean curvature of the grain's surface at p (body frame; (a/b² + a/c²)/2 at (a, 0, 0) of
/// the ellipsoid).
inline double mean_curvature(const Superquadric& s, const Vec3& p) {
  double G;
  Vec3 g;
  Sym3 H;
  s.gauge(p, G, g, H);
  const double g2 = norm2(g);
  double ghg = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ghg += g[i] * H(i, j) * g[j];
  const double trace = H.xx + H.yy + H.zz;
  return G * (g2 * trace - ghg) / (2.0 * g2 * std::sqrt(g2));
}

/// How far the contact radius may be from the grain's equivalent radius, either way.
inline constexpr double kCurvatureRadiusRange = 10.0;

/// The contact radius 1/κ of a grain of equivalent radius r_eq, clamped to
/// [r_eq / 10, 10 r_eq]: a face of blockiness 20 is flat in its middle (κ → 0, R → ∞, a rigid
/// contact) and a corner may be far sharper than the grain, where the Hertz law of a smooth
/// point contact on a body of that size holds no better than with r_eq (LIGGGHTS bounds R* above
/// by its curvatureLimitFactor times the equivalent R*, for the same reason).
inline double curvature_radius(double kappa, double r_eq) {
  if (!(kappa * kCurvatureRadiusRange * r_eq > 1.0)) return kCurvatureRadiusRange * r_eq;
  return std::max(1.0 / kappa, r_eq / kCurvatureRadiusRange);
}

}  // namespace granflow::dem

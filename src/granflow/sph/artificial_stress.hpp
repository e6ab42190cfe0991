#pragma once
// Gray, Monaghan & Swift (2001) artificial stress against the tensile instability
// (PHYSICS.md §2 Artificial stress, with the corrected R^yy).
#include <cmath>

#include "granflow/core/vec.hpp"

namespace granflow::sph {

struct ArtificialStress {
  double xx = 0.0, yy = 0.0, xy = 0.0;
  bool active() const { return xx != 0.0 || yy != 0.0 || xy != 0.0; }
};

/// R = back-rotated (−ε σ^p/ρ² where the principal stress σ^p is tensile, else 0).
inline ArtificialStress artificial_stress(double sxx, double syy, double sxy, double rho,
                                          double epsilon) {
  ArtificialStress r;
  if (epsilon == 0.0) return r;
  // No tensile principal stress (the usual granular state): nothing to add, no trigonometry.
  const double mean = 0.5 * (sxx + syy), half = 0.5 * (sxx - syy);
  if (mean + std::sqrt(half * half + sxy * sxy) <= 0.0) return r;
  const double theta = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  const double c = std::cos(theta), s = std::sin(theta);
  const double cc = c * c, ss = s * s, cs = c * s;
  const double p1 = cc * sxx + 2.0 * cs * sxy + ss * syy;
  const double p2 = ss * sxx - 2.0 * cs * sxy + cc * syy;
  const double inv_rho2 = 1.0 / (rho * rho);
  const double r1 = p1 > 0.0 ? -epsilon * p1 * inv_rho2 : 0.0;
  const double r2 = p2 > 0.0 ? -epsilon * p2 * inv_rho2 : 0.0;
  if (r1 == 0.0 && r2 == 0.0) return r;
  r.xx = r1 * cc + r2 * ss;
  r.yy = r1 * ss + r2 * cc;
  r.xy = (r1 - r2) * cs;
  return r;
}

/// f_ij^n = (W(r_ij)/W(Δx))^n of the pair term, from W(r_ij) and 1/W(Δx).
inline double artificial_stress_factor(double w, double inv_w_dx, double exponent) {
  return std::pow(w * inv_w_dx, exponent);
}

/// The pair's artificial-stress part of the momentum equation (PHYSICS.md §2):
/// f_ij^n (R_i + R_j)·∇_i W_ij per unit mass of j; antisymmetric in i, j as the stress term.
inline Vec2 artificial_stress_term(double fn, const ArtificialStress& r_i,
                                   const ArtificialStress& r_j, const Vec2& g) {
  const double txx = fn * (r_i.xx + r_j.xx), tyy = fn * (r_i.yy + r_j.yy);
  const double txy = fn * (r_i.xy + r_j.xy);
  return {{txx * g[0] + txy * g[1], txy * g[0] + tyy * g[1]}};
}

}  // namespace granflow::sph

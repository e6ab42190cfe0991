#include "granflow/sph/drucker_prager.hpp"

#include <algorithm>
#include <cmath>

namespace granflow::sph {

DruckerPrager make_drucker_prager(double youngs_modulus, double poisson_ratio,
                                  double friction_angle, double dilatancy_angle, double cohesion,
                                  bool elastic_only, DilatancyPotential potential) {
  // PHYSICS.md §2 Constitutive model: plane-strain Drucker–Prager constants.
  DruckerPrager m;
  m.bulk_modulus = youngs_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio));
  m.shear_modulus = youngs_modulus / (2.0 * (1.0 + poisson_ratio));
  const double t = std::tan(friction_angle);
  const double root = std::sqrt(9.0 + 12.0 * t * t);
  m.alpha_phi = t / root;
  m.k_c = 3.0 * cohesion / root;
  const double tp = std::tan(dilatancy_angle);
  m.alpha_psi = potential == DilatancyPotential::paper ? 3.0 * std::sin(dilatancy_angle)
                                                       : tp / std::sqrt(9.0 + 12.0 * tp * tp);
  m.elastic_only = elastic_only;
  return m;
}

Invariants invariants(const PlaneStress& s) {
  Invariants v;
  v.i1 = s.xx + s.yy + s.zz;
  const double p = v.i1 / 3.0;
  v.s = {s.xx - p, s.yy - p, s.zz - p, s.xy};
  v.j2 = 0.5 * (v.s.xx * v.s.xx + v.s.yy * v.s.yy + v.s.zz * v.s.zz) + v.s.xy * v.s.xy;
  return v;
}

double yield_function(const DruckerPrager& m, const PlaneStress& s) {
  const Invariants v = invariants(s);
  return std::sqrt(v.j2) + m.alpha_phi * v.i1 - m.k_c;
}

StressRateResult stress_rate(const DruckerPrager& m, const PlaneStress& s,
                             const VelocityGradient& l) {
  // PHYSICS.md §2 Velocity gradient: strain rate (ε̇_zz = 0) and spin.
  const double exx = l.xx, eyy = l.yy, exy = 0.5 * (l.xy + l.yx);
  const double w = 0.5 * (l.xy - l.yx);  // ω̇^{xy}
  const double ev = exx + eyy;
  const double third = ev / 3.0;
  const double K = m.bulk_modulus, G = m.shear_modulus;

  StressRateResult out;
  // Jaumann terms σ^{αγ}ω̇^{βγ} + σ^{γβ}ω̇^{αγ} in plane strain.
  out.rate.xx = 2.0 * s.xy * w + 2.0 * G * (exx - third) + K * ev;
  out.rate.yy = -2.0 * s.xy * w + 2.0 * G * (eyy - third) + K * ev;
  out.rate.zz = 2.0 * G * (-third) + K * ev;
  out.rate.xy = w * (s.yy - s.xx) + 2.0 * G * exy;
  if (m.elastic_only) return out;

  const Invariants v = invariants(s);
  if (v.j2 <= 0.0) return out;
  const double sqrt_j2 = std::sqrt(v.j2);
  const double f = sqrt_j2 + m.alpha_phi * v.i1 - m.k_c;
  // On the yield surface within round-off of the stress scale (the return leaves f ≈ 0).
  const double tol = 1e-9 * (sqrt_j2 + std::abs(m.alpha_phi * v.i1) + m.k_c);
  if (f < -tol) return out;
  const double s_dot_e = v.s.xx * exx + v.s.yy * eyy + 2.0 * v.s.xy * exy;  // s^{mn} ε̇^{mn}
  const double g_over = G / sqrt_j2;
  // PHYSICS.md §2: λ̇ = [3 α_φ K ε̇_v + (G/√J2) s:ε̇] / [9 α_φ α_ψ K + G]
  // (= 27 α_φ K sin ψ + G for the paper's α_ψ = 3 sin ψ).
  const double lambda =
      (3.0 * m.alpha_phi * K * ev + g_over * s_dot_e) / (9.0 * m.alpha_phi * m.alpha_psi * K + G);
  if (lambda <= 0.0) return out;
  const double vol = 3.0 * K * m.alpha_psi * lambda;  // 9K sin ψ λ̇ for the paper's α_ψ
  out.rate.xx -= vol + lambda * g_over * v.s.xx;
  out.rate.yy -= vol + lambda * g_over * v.s.yy;
  out.rate.zz -= vol + lambda * g_over * v.s.zz;
  out.rate.xy -= lambda * g_over * v.s.xy;
  out.lambda_dot = lambda;
  out.plastic_strain_rate = lambda / std::sqrt(3.0);
  return out;
}

ReturnResult return_to_yield(const DruckerPrager& m, PlaneStress& s) {
  ReturnResult r;
  if (m.elastic_only) return r;
  double i1 = s.xx + s.yy + s.zz;
  // (1) Tension cracking: move the stress back to the apex plane I1 = k_c/α_φ.
  if (m.alpha_phi > 0.0 && -m.alpha_phi * i1 + m.k_c < 0.0) {
    const double shift = (i1 - m.k_c / m.alpha_phi) / 3.0;
    s.xx -= shift;
    s.yy -= shift;
    s.zz -= shift;
    i1 = m.k_c / m.alpha_phi;
    r.cracked = true;
    // The tensile volumetric strain the stress no longer carries is an opening (docs/sph.md
    // Crack closure): ΔI1 = 3K Δε_v.
    r.opening = shift / m.bulk_modulus;
  }
  // (2) Scaling of the deviator onto the yield surface.
  const Invariants v = invariants(s);
  const double limit = std::max(-m.alpha_phi * i1 + m.k_c, 0.0);
  if (limit * limit >= v.j2) return r;  // inside: no square root needed (both sides ≥ 0)
  const double sqrt_j2 = std::sqrt(v.j2);
  if (limit < sqrt_j2) {
    const double ratio = limit / sqrt_j2;
    const double p = i1 / 3.0;
    s.xx = p + ratio * v.s.xx;
    s.yy = p + ratio * v.s.yy;
    s.zz = p + ratio * v.s.zz;
    s.xy = ratio * v.s.xy;
    r.scaled = true;
    // Deviatoric plastic strain of the removed part (1 − r) s / (2G), in the equivalent measure.
    r.plastic_strain = (1.0 - ratio) * sqrt_j2 / (std::sqrt(3.0) * m.shear_modulus);
  }
  return r;
}

double close_cracks(VelocityGradient& l, double opening, double dt) {
  const double ev = l.xx + l.yy;
  if (opening <= 0.0 || ev >= 0.0 || dt <= 0.0) return 0.0;
  const double closed = std::min(opening, -ev * dt);
  l.xx += 0.5 * closed / dt;
  l.yy += 0.5 * closed / dt;
  return closed;
}

double dilatancy_scale(double dilation, double max_dilation) {
  if (max_dilation <= 0.0 || dilation <= 0.0) return 1.0;
  return std::max(0.0, 1.0 - dilation / max_dilation);
}

}  // namespace granflow::sph

#pragma once
// Normal contact laws (PHYSICS.md §1 Normal force): Hertz with restitution damping, and a
// linear spring–dashpot. Each is a Params struct with precomputed constants and a pure inline
// function; the pair loop is a template over the law (no virtual call per contact).
#include <algorithm>
#include <cmath>

#include "granflow/dem/contact/rot_ops.hpp"

namespace granflow::dem {

/// What a normal law returns: the (clamped) normal force magnitude and the stiffnesses and
/// tangential damping the tangential and rolling laws need at this overlap.
struct NormalResult {
  double fn;       // normal force; >= 0 when clamped (no attraction while separating)
  double kn;       // normal stiffness k_n used by the rolling law (PHYSICS.md §1 Rolling)
  double kt;       // tangential stiffness k_t
  double gamma_t;  // tangential damping coefficient γ_t >= 0
};

struct HertzNormal {
  struct Params {
    double e_star = 0.0;   // effective Young's modulus E*
    double g_star = 0.0;   // effective shear modulus G*
    double damping = 0.0;  // −2√(5/6) β >= 0, β from the restitution mapping
    bool clamp = true;     // F_n >= 0 (no attraction); false: LIGGGHTS' default limitForce off
    // Precomputed: damping·√(2E*) and damping·√(8G*), so γ = that · (m* √(R*δ))^{1/2}.
    double damp_n = 0.0, damp_t = 0.0;
  };
  /// PHYSICS.md §1: S_n = 2E*√(R*δ), k_n = 4/3 E*√(R*δ), γ_n = −2√(5/6)β√(S_n m*),
  /// F_n = k_n δ − γ_n v_n, clamped at zero; S_t = k_t = 8G*√(R*δ), γ_t = −2√(5/6)β√(S_t m*).
  GRANFLOW_DEM_INLINE static NormalResult eval(const Params& p, double delta, double vn,
                                               double r_eff, double m_eff) {
    const double root = sqrt_ieee(r_eff * delta);
    const double kn = (4.0 / 3.0) * p.e_star * root;
    const double kt = 8.0 * p.g_star * root;
    const double q = sqrt_ieee(m_eff * root);  // √(S_n m*) = √(2E*) q, √(S_t m*) = √(8G*) q
    const double f = kn * delta - p.damp_n * q * vn;
    return {p.clamp ? std::max(f, 0.0) : f, kn, kt, p.damp_t * q};
  }
};

struct LinearNormal {
  struct Params {
    double kn = 0.0;        // constant normal stiffness, N/m
    double kt_ratio = 0.0;  // k_t / k_n (4G*/E*, the Hertz–Mindlin ratio at equal overlap)
    double damping = 0.0;   // −2β >= 0 (exact restitution for a linear spring without clamp)
    bool clamp = true;
  };
  /// F_n = k_n δ − γ_n v_n, γ_n = −2β√(k_n m*), clamped at zero; k_t = ratio k_n.
  GRANFLOW_DEM_INLINE static NormalResult eval(const Params& p, double delta, double vn,
                                               double /*r_eff*/, double m_eff) {
    const double kt = p.kt_ratio * p.kn;
    const double f = p.kn * delta - p.damping * sqrt_ieee(p.kn * m_eff) * vn;
    return {p.clamp ? std::max(f, 0.0) : f, p.kn, kt, p.damping * sqrt_ieee(kt * m_eff)};
  }
};

}  // namespace granflow::dem

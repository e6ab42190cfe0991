#pragma once
// The pair terms of the SPH rate equations (PHYSICS.md §2): the contribution of one pair (i, j)
// to the continuity rate, the velocity gradient and the momentum equation, from the pair's
// kernel gradient g = ∇_i W_ij = x_ij (∂W/∂r)/r (WendlandC2::gradient_factor). Pure functions,
// called by the solver's pair loops; the artificial viscosity and stress are in their headers.
#include "granflow/core/vec.hpp"
#include "granflow/sph/drucker_prager.hpp"

namespace granflow::sph {

/// Continuity (PHYSICS.md §2): m_j v_ij·∇_i W_ij, the pair's dρ_i/dt. The same for j
/// (v_ji·∇_j W_ji = v_ij·∇_i W_ij) with equal masses.
inline double continuity_term(double mass, const Vec2& v_ij, const Vec2& g) {
  return mass * (v_ij[0] * g[0] + v_ij[1] * g[1]);
}

/// Velocity gradient (PHYSICS.md §2): (m_j/ρ_j)(v_j − v_i) ⊗ ∇_i W_ij, the pair's L_i, from
/// v_ij = v_i − v_j and the volume-weighted gradient vg = (m_j/ρ_j) ∇_i W_ij. For L_j pass
/// (m_i/ρ_i) ∇_i W_ij: v_ji ⊗ ∇_j W_ji = v_ij ⊗ ∇_i W_ij. With x_ij for v_ij it is the pair's
/// renormalisation matrix B_i = Σ_j (m_j/ρ_j)(x_j − x_i) ⊗ ∇_i W_ij.
inline VelocityGradient velocity_gradient_term(const Vec2& v_ij, const Vec2& vg) {
  return {-(v_ij[0] * vg[0]), -(v_ij[0] * vg[1]), -(v_ij[1] * vg[0]), -(v_ij[1] * vg[1])};
}

/// The stress part of the momentum equation (PHYSICS.md §2, erratum σ_j/ρ_j²):
/// (M_i + M_j − Π I)·∇_i W_ij per unit mass of j, with M = σ/ρ² (times B⁻ᵀ where the
/// gradient is renormalised) of each particle and the artificial viscosity Π. Antisymmetric in
/// i, j (g changes sign, the rest not), so the pair conserves momentum exactly.
inline Vec2 stress_term(const VelocityGradient& m_i, const VelocityGradient& m_j, double visc,
                        const Vec2& g) {
  return {{(m_i.xx + m_j.xx - visc) * g[0] + (m_i.xy + m_j.xy) * g[1],
           (m_i.yx + m_j.yx) * g[0] + (m_i.yy + m_j.yy - visc) * g[1]}};
}

/// Stress diffusion (docs/sph.md Stress diffusion): the pair's stress difference σ_i − σ_j less
/// its geostatic part σ^g_ij, whose σ_yy is geo_yy = −ρ0 g·x_ij and whose σ_xx, σ_zz are
/// k0 geo_yy. Times V_j (∂W/∂r)/r and summed it is the SPH Laplacian of σ up to the factor
/// −2 ζ h c (exact zero for a geostatic field); for j the difference changes sign.
inline PlaneStress stress_diffusion_difference(const PlaneStress& s_i, const PlaneStress& s_j,
                                               double geo_yy, double k0) {
  const double geo_xx = k0 * geo_yy;
  return {s_i.xx - s_j.xx - geo_xx, s_i.yy - s_j.yy - geo_yy, s_i.zz - s_j.zz - geo_xx,
          s_i.xy - s_j.xy};
}

}  // namespace granflow::sph

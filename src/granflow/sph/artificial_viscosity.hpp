#pragma once
// Monaghan artificial viscosity (PHYSICS.md §2 Artificial viscosity) and Balsara's shear switch.
#include <cmath>

namespace granflow::sph {

/// The constants of Π_ij, precomputed once: h, η² = 0.01 h², α_Π c and β_Π.
struct MonaghanViscosity {
  double h = 0.0;
  double eta2 = 0.0;
  double alpha_c = 0.0;  // α_Π c
  double beta = 0.0;     // β_Π

  MonaghanViscosity() = default;
  MonaghanViscosity(double smoothing_length, double alpha, double beta_pi, double sound_speed)
      : h(smoothing_length),
        eta2(0.01 * smoothing_length * smoothing_length),
        alpha_c(alpha * sound_speed),
        beta(beta_pi) {}
};

/// Π_ij = (−α_Π c φ_ij + β_Π φ_ij²)/ρ̄_ij with φ_ij = h v_ij·x_ij/(r² + η²) and
/// ρ̄_ij = (ρ_i + ρ_j)/2 for approaching particles (v_ij·x_ij < 0), 0 for separating ones.
/// `vr` = v_ij·x_ij, `r2` = |x_ij|².
inline double monaghan_viscosity(const MonaghanViscosity& p, double vr, double r2, double rho_i,
                                 double rho_j) {
  if (!(vr < 0.0)) return 0.0;
  const double phi = p.h * vr / (r2 + p.eta2);
  return (-p.alpha_c * phi + p.beta * phi * phi) / (0.5 * (rho_i + rho_j));
}

/// Balsara's switch (Balsara 1995, J. Comput. Phys. 121:357, Eq. 4.1), the share of a particle's
/// velocity gradient that is compression or expansion rather than rotation:
/// f = |∇·v| / (|∇·v| + |∇×v| + 1e-4 c/h), from L = ∇v (L.xy = ∂v_x/∂y). Π_ij times
/// (f_i + f_j)/2 keeps the viscosity in shocks and impacts (f → 1) and removes it from shear
/// flow (f → 0 for simple shear), where its α_Π h c dissipation is numerical only.
/// `floor` = balsara_floor(c, h).
inline double balsara_switch(double l_xx, double l_xy, double l_yx, double l_yy, double floor) {
  const double div = std::abs(l_xx + l_yy), curl = std::abs(l_yx - l_xy);
  return div / (div + curl + floor);
}

/// The switch's floor 1e-4 c/h (Balsara's 1e-4 c_s/h): f → 0 where the flow is at rest.
inline double balsara_floor(double sound_speed, double h) {
  return 1e-4 * sound_speed / h;
}

}  // namespace granflow::sph

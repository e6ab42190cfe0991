#pragma once
// Elastic–plastic spring–dashpot rolling resistance, Ai et al. 2011 type C, LIGGGHTS
// `rolling_friction epsd` (PHYSICS.md §1 Rolling resistance).
#include <cmath>

#include "granflow/core/vec.hpp"
#include "granflow/dem/contact/rot_ops.hpp"

namespace granflow::dem {

struct EpsdRolling {
  struct Params {
    double mu_r = 0.0;   // rolling friction coefficient μ_r
    double eta_r = 0.0;  // rolling damping ratio η_r
  };
  /// Updates the spring torque history `mk` and returns the rolling torque on i (−it on j).
  /// `wr` is ω_i − ω_j with its normal component removed; `i_r` the rolling inertia.
  /// k_r = 2.25 k_n μ_r² R*²; M_k ← M_k − k_r ω_r Δt, capped at μ_r R* F_n (damping off when
  /// capped); otherwise M_d = −2η_r√(I_r k_r) ω_r.
  template <class R>
  GRANFLOW_DEM_INLINE static R torque(const Params& p, R& mk, const R& wr, double kn, double r_eff,
                                      double i_r, double fn, double dt) {
    if (p.mu_r <= 0.0) {
      mk = R{};
      return R{};
    }
    const double kr = 2.25 * kn * p.mu_r * p.mu_r * r_eff * r_eff;
    mk -= (kr * dt) * wr;
    const double cap = p.mu_r * r_eff * std::abs(fn);  // μ_r R* |F_n|
    const double mag = rot_norm(mk);
    if (mag > cap) {
      mk = mag > 0.0 ? mk * (cap / mag) : R{};
      return mk;
    }
    return mk - (2.0 * p.eta_r * sqrt_ieee(i_r * kr)) * wr;
  }
};

}  // namespace granflow::dem

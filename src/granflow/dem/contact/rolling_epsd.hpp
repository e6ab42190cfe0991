#pragma once
// Elastic–plastic spring–dashpot rolling resistance, Ai et al. 2011 type C, LIGGGHTS
// `rolling_friction epsd` (PHYSICS.md §1 Rolling resistance), templated on the number type
// (contact/number.hpp).
#include "granflow/dem/contact/number.hpp"

namespace granflow::dem {

struct EpsdRolling {
  template <class T>
  struct ParamsOf {
    T mu_r{};   // rolling friction coefficient μ_r
    T eta_r{};  // rolling damping ratio η_r
    template <class F, class... O>
    GRANFLOW_DEM_INLINE void zip(F&& f, const O&... o) {
      f(mu_r, o.mu_r...);
      f(eta_r, o.eta_r...);
    }
  };
  using Params = ParamsOf<double>;
  /// Updates the spring torque history `mk` and returns the rolling torque on i (−it on j).
  /// `wr` is ω_i − ω_j with its normal component removed; `i_r` the rolling inertia.
  /// k_r = 2.25 k_n μ_r² R*²; M_k ← M_k − k_r ω_r Δt, capped at μ_r R* F_n (damping off when
  /// capped); otherwise M_d = −2η_r√(I_r k_r) ω_r. μ_r = 0: no torque, no spring.
  template <class T, class R>
  GRANFLOW_DEM_INLINE static R torque(const ParamsOf<T>& p, R& mk, const R& wr, T kn, T r_eff,
                                      T i_r, T fn, double dt) {
    using M = Math<T>;
    const T kr = 2.25 * kn * p.mu_r * p.mu_r * r_eff * r_eff;
    const R spring = mk - (kr * dt) * wr;
    const T cap = p.mu_r * r_eff * M::abs(fn);  // μ_r R* |F_n|
    const T mag = rot_norm_of<T>(spring);
    const auto capped = M::gt(mag, cap);
    const R held = M::choose(
        capped,
        [&]() GRANFLOW_DEM_INLINE_LAMBDA {
          return M::choose(
              M::gt(mag, 0.0), [&]() GRANFLOW_DEM_INLINE_LAMBDA { return spring * (cap / mag); },
              [&]() GRANFLOW_DEM_INLINE_LAMBDA { return R{}; });
        },
        [&]() GRANFLOW_DEM_INLINE_LAMBDA { return spring; });
    const R roll = M::choose(
        capped, [&]() GRANFLOW_DEM_INLINE_LAMBDA { return held; },
        [&]()
            GRANFLOW_DEM_INLINE_LAMBDA { return held - (2.0 * p.eta_r * M::sqrt(i_r * kr)) * wr; });
    const auto off = M::le(p.mu_r, 0.0);
    mk = M::select(off, R{}, held);
    return M::select(off, R{}, roll);
  }
};

}  // namespace granflow::dem

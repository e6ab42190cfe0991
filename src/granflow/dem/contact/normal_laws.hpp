#pragma once
// Normal contact laws (PHYSICS.md §1 Normal force): Hertz with restitution damping, and a
// linear spring–dashpot. Each is a Params struct with precomputed constants and a pure inline
// function, templated on the number type (contact/number.hpp) so that one source serves one
// contact (double) and the lanes; the pair loop is a template over the law (no virtual call).
// Each law also names itself for the config (kName, kLabel), says whether the lane loop serves
// it (kLanes) and makes its parameters from the effective moduli E*, G* and the contact
// settings (make_params). The table of laws is normal_law_table.hpp.
#include <cmath>

#include "granflow/dem/contact/contact_settings.hpp"
#include "granflow/dem/contact/number.hpp"

namespace granflow::dem {

/// What a normal law returns: the (clamped) normal force magnitude and the stiffnesses and
/// tangential damping the tangential and rolling laws need at this overlap.
template <class T>
struct NormalResultOf {
  T fn;       // normal force; >= 0 when clamped (no attraction while separating)
  T kn;       // normal stiffness k_n used by the rolling law (PHYSICS.md §1 Rolling)
  T kt;       // tangential stiffness k_t
  T gamma_t;  // tangential damping coefficient γ_t >= 0
};
using NormalResult = NormalResultOf<double>;

/// F_n where `clamp` is set and F_n < 0: zero (std::max(f, 0.0)); elsewhere f.
template <class T, class M>
GRANFLOW_DEM_INLINE T clamped_force(const M& clamp, const T& f) {
  return Math<T>::select(clamp, Math<T>::select(Math<T>::lt(f, 0.0), T{}, f), f);
}

struct HertzNormal {
  static constexpr const char* kName = "hertz";
  static constexpr const char* kLabel = "Hertz (default)";
  static constexpr bool kLanes = true;
  template <class T>
  struct ParamsOf {
    T e_star{};   // effective Young's modulus E*
    T g_star{};   // effective shear modulus G*
    T damping{};  // −2√(5/6) β >= 0, β from the restitution mapping
    // F_n >= 0 (no attraction); false: LIGGGHTS' default limitForce off.
    typename Math<T>::Mask clamp = Math<T>::mask(true);
    // Precomputed: damping·√(2E*) and damping·√(8G*), so γ = that · (m* √(R*δ))^{1/2}.
    T damp_n{}, damp_t{};
    /// f(this member, the same member of each o) for each member (gathering lanes).
    template <class F, class... O>
    GRANFLOW_DEM_INLINE void zip(F&& f, const O&... o) {
      f(e_star, o.e_star...);
      f(g_star, o.g_star...);
      f(damping, o.damping...);
      f(clamp, o.clamp...);
      f(damp_n, o.damp_n...);
      f(damp_t, o.damp_t...);
    }
  };
  using Params = ParamsOf<double>;
  /// PHYSICS.md §1 Normal force: γ_n = −2√(5/6)β√(S_n m*), so damping = −2√(5/6)β.
  static Params make_params(double e_star, double g_star, const ContactSettings& s) {
    Params p;
    p.e_star = e_star;
    p.g_star = g_star;
    p.damping = -2.0 * std::sqrt(5.0 / 6.0) * s.beta;
    p.clamp = s.clamp_normal_force;
    p.damp_n = p.damping * std::sqrt(2.0 * p.e_star);
    p.damp_t = p.damping * std::sqrt(8.0 * p.g_star);
    return p;
  }
  /// PHYSICS.md §1: S_n = 2E*√(R*δ), k_n = 4/3 E*√(R*δ), γ_n = −2√(5/6)β√(S_n m*),
  /// F_n = k_n δ − γ_n v_n, clamped at zero; S_t = k_t = 8G*√(R*δ), γ_t = −2√(5/6)β√(S_t m*).
  template <class T>
  GRANFLOW_DEM_INLINE static NormalResultOf<T> eval(const ParamsOf<T>& p, T delta, T vn, T r_eff,
                                                    T m_eff) {
    const T root = Math<T>::sqrt(r_eff * delta);
    const T kn = (4.0 / 3.0) * p.e_star * root;
    const T kt = 8.0 * p.g_star * root;
    const T q = Math<T>::sqrt(m_eff * root);  // √(S_n m*) = √(2E*) q, √(S_t m*) = √(8G*) q
    const T f = kn * delta - p.damp_n * q * vn;
    return {clamped_force(p.clamp, f), kn, kt, p.damp_t * q};
  }
};

struct LinearNormal {
  static constexpr const char* kName = "linear";
  static constexpr const char* kLabel = "linear spring–dashpot";
  static constexpr bool kLanes = false;
  template <class T>
  struct ParamsOf {
    T kn{};        // constant normal stiffness, N/m
    T kt_ratio{};  // k_t / k_n (4G*/E*, the Hertz–Mindlin ratio at equal overlap)
    T damping{};   // −2β >= 0 (exact restitution for a linear spring without clamp)
    typename Math<T>::Mask clamp = Math<T>::mask(true);
    template <class F, class... O>
    GRANFLOW_DEM_INLINE void zip(F&& f, const O&... o) {
      f(kn, o.kn...);
      f(kt_ratio, o.kt_ratio...);
      f(damping, o.damping...);
      f(clamp, o.clamp...);
    }
  };
  using Params = ParamsOf<double>;
  /// k_n from the settings; k_t/k_n = 4G*/E*, the Hertz–Mindlin ratio k_t/S_n at equal overlap.
  static Params make_params(double e_star, double g_star, const ContactSettings& s) {
    Params p;
    p.kn = s.linear_stiffness;
    p.kt_ratio = 4.0 * g_star / e_star;
    p.damping = -2.0 * s.beta;
    p.clamp = s.clamp_normal_force;
    return p;
  }
  /// F_n = k_n δ − γ_n v_n, γ_n = −2β√(k_n m*), clamped at zero; k_t = ratio k_n.
  template <class T>
  GRANFLOW_DEM_INLINE static NormalResultOf<T> eval(const ParamsOf<T>& p, T delta, T vn,
                                                    T /*r_eff*/, T m_eff) {
    const T kt = p.kt_ratio * p.kn;
    const T f = p.kn * delta - p.damping * Math<T>::sqrt(p.kn * m_eff) * vn;
    return {clamped_force(p.clamp, f), p.kn, kt, p.damping * Math<T>::sqrt(kt * m_eff)};
  }
};

}  // namespace granflow::dem

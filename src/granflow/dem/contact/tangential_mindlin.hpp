#pragma once
// Mindlin tangential spring with history and Coulomb limit (PHYSICS.md §1 Tangential force),
// templated on the number type (contact/number.hpp).
#include "granflow/dem/contact/number.hpp"

namespace granflow::dem {

struct MindlinTangential {
  template <class T>
  struct ParamsOf {
    T mu{};  // sliding friction coefficient μ_s
    template <class F, class... O>
    GRANFLOW_DEM_INLINE void zip(F&& f, const O&... o) {
      f(mu, o.mu...);
    }
  };
  using Params = ParamsOf<double>;
  /// Updates the spring history `xi` (a displacement) and returns the tangential force on i.
  /// The arithmetic is antisymmetric under i <-> j (n, v_t, ξ all change sign), so a full
  /// neighbour list keeps both copies of a contact's history exactly opposite.
  template <class T, class V>
  GRANFLOW_DEM_INLINE static V force(const ParamsOf<T>& p, V& xi, const V& n, const V& vt,
                                     double dt, T kt, T gamma_t, T fn) {
    using M = Math<T>;
    // Rotate the spring onto the current tangent plane, keeping its length.
    const T len2 = norm2(xi);
    xi = M::choose(
        M::gt(len2, 0.0),
        [&]() GRANFLOW_DEM_INLINE_LAMBDA {
          const V xp = xi - dot(xi, n) * n;
          const T now2 = norm2(xp);
          return M::choose(
              M::gt(now2, 0.0),
              [&]() GRANFLOW_DEM_INLINE_LAMBDA { return xp * M::sqrt(len2 / now2); },
              [&]() GRANFLOW_DEM_INLINE_LAMBDA { return xp; });
        },
        [&]() GRANFLOW_DEM_INLINE_LAMBDA { return xi; });
    xi += vt * dt;
    const V fs = xi * (-kt);
    const T fs2 = norm2(fs);
    const T limit = p.mu * M::abs(fn);  // μ_s |F_n|
    // Sliding: force at the Coulomb limit, spring cut back to it, no damping term.
    const auto slide = M::either(M::gt(fs2, limit * limit), M::le(limit, 0.0));
    const V ft = M::choose(
        slide,
        [&]() GRANFLOW_DEM_INLINE_LAMBDA {
          return M::choose(
              M::gt(fs2, 0.0),
              [&]() GRANFLOW_DEM_INLINE_LAMBDA { return fs * (limit / M::sqrt(fs2)); },
              [&]() GRANFLOW_DEM_INLINE_LAMBDA { return V{}; });
        },
        [&]() GRANFLOW_DEM_INLINE_LAMBDA { return fs - gamma_t * vt; });
    xi = M::choose(
        slide,
        [&]() GRANFLOW_DEM_INLINE_LAMBDA {
          return M::choose(
              M::gt(kt, 0.0), [&]() GRANFLOW_DEM_INLINE_LAMBDA { return ft * (-1.0 / kt); },
              [&]() GRANFLOW_DEM_INLINE_LAMBDA { return V{}; });
        },
        [&]() GRANFLOW_DEM_INLINE_LAMBDA { return xi; });
    return ft;
  }
};

}  // namespace granflow::dem

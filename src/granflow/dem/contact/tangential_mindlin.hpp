#pragma once
// Mindlin tangential spring with history and Coulomb limit (PHYSICS.md §1 Tangential force).
#include <cmath>

#include "granflow/core/vec.hpp"
#include "granflow/dem/contact/rot_ops.hpp"

namespace granflow::dem {

struct MindlinTangential {
  struct Params {
    double mu = 0.0;  // sliding friction coefficient μ_s
  };
  /// Updates the spring history `xi` (a displacement) and returns the tangential force on i.
  /// The arithmetic is antisymmetric under i <-> j (n, v_t, ξ all change sign), so a full
  /// neighbour list keeps both copies of a contact's history exactly opposite.
  template <int D>
  GRANFLOW_DEM_INLINE static Vec<D> force(const Params& p, Vec<D>& xi, const Vec<D>& n,
                                          const Vec<D>& vt, double dt, double kt, double gamma_t,
                                          double fn) {
    // Rotate the spring onto the current tangent plane, keeping its length.
    const double len2 = norm2(xi);
    if (len2 > 0.0) {
      xi -= dot(xi, n) * n;
      const double now2 = norm2(xi);
      if (now2 > 0.0) xi *= sqrt_ieee(len2 / now2);
    }
    xi += vt * dt;
    const Vec<D> fs = xi * (-kt);
    const double fs2 = norm2(fs);
    const double limit = p.mu * std::abs(fn);  // μ_s |F_n|
    if (fs2 > limit * limit || limit <= 0.0) {
      // Sliding: force at the Coulomb limit, spring cut back to it, no damping term.
      const Vec<D> ft = fs2 > 0.0 ? fs * (limit / sqrt_ieee(fs2)) : Vec<D>{};
      xi = kt > 0.0 ? ft * (-1.0 / kt) : Vec<D>{};
      return ft;
    }
    return fs - gamma_t * vt;
  }
};

}  // namespace granflow::dem

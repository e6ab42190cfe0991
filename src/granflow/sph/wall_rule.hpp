#pragma once
// The wall rule of the boundary particles (docs/sph.md Boundaries): from the stress a boundary
// particle extrapolated from the material and the material's velocity next to it, the ghost
// stress and velocity that make the wall no-slip, free-slip, Coulomb or frictional.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "granflow/core/vec.hpp"

namespace granflow::sph {

enum class WallSlip : std::uint8_t { no_slip, free_slip, coulomb, friction };

/// The wall model, constants precomputed once.
struct WallRule {
  WallSlip slip = WallSlip::no_slip;
  double friction = 0.4;        // μ_w of the Coulomb and friction walls
  double inv_slip_speed = 0.0;  // friction wall: 1/(slip speed of the full traction)
};

/// In-plane stress of a boundary particle (σ_zz does not enter the sums).
struct GhostStress {
  double xx = 0.0, yy = 0.0, xy = 0.0;
};

struct WallGhost {
  GhostStress stress;
  Vec2 velocity;  // in the velocity gradient
};

/// The ghost of a boundary particle with inward wall normal n (unit), wall velocity v_w, the
/// material's mean velocity u relative to the wall and the extrapolated stress s, whose normal
/// stresses carry the body-force term −`depth_shift` (the ghost lies deeper than the wall line).
/// In the wall frame (n, t = ẑ × n) the wall's shear traction τ is the mean of the material's
/// σ_nt and the ghost's, so the ghost's σ_nt = 2τ − σ_nt. No-slip: τ = σ_nt and the ghost
/// velocity 2v_w − ṽ (zero velocity on the wall line). Free-slip: τ = 0 and only the normal
/// relative velocity mirrored, v_w + u − 2(u·n)n. Coulomb: τ = σ_nt up to μ_w max(−σ_nn, 0);
/// above, τ = ±μ_w max(−σ_nn, 0) and the free-slip velocity (the wall slides). Friction: the
/// Coulomb wall whose τ also resists the slip u_t along the wall, τ = σ_nt + μ_w |σ_nn,w|
/// clamp(u_t/slip speed, −1, 1) with σ_nn,w = σ_nn + depth_shift/2 on the wall line (a
/// stress-free material next to the wall has no σ_nt of its own to brake it).
inline WallGhost wall_rule(const WallRule& rule, GhostStress s, double depth_shift, const Vec2& u,
                           const Vec2& v_w, const Vec2& n) {
  const double nx = n[0], ny = n[1];
  const double tx = -ny, ty = nx;
  const double snt = nx * tx * s.xx + (nx * ty + ny * tx) * s.xy + ny * ty * s.yy;
  double tau = snt;
  bool slide = rule.slip == WallSlip::free_slip;
  if (slide) {
    tau = 0.0;
  } else if (rule.slip != WallSlip::no_slip) {
    const bool traction = rule.slip == WallSlip::friction;
    const double snn = nx * nx * s.xx + 2.0 * nx * ny * s.xy + ny * ny * s.yy;
    const double limit = rule.friction * std::max(-(traction ? snn + 0.5 * depth_shift : snn), 0.0);
    if (traction) {
      const double ut = u[0] * tx + u[1] * ty;
      tau += limit * std::clamp(ut * rule.inv_slip_speed, -1.0, 1.0);
    }
    if (std::abs(tau) > limit) {
      slide = true;
      tau = std::copysign(limit, tau);
    }
  }
  if (tau != snt) {
    const double d = 2.0 * (snt - tau);
    s.xx -= d * (2.0 * nx * tx);
    s.yy -= d * (2.0 * ny * ty);
    s.xy -= d * (nx * ty + ny * tx);
  }
  WallGhost g{s, {}};
  if (slide) {
    const double un = u[0] * nx + u[1] * ny;
    g.velocity = {{v_w[0] + u[0] - 2.0 * un * nx, v_w[1] + u[1] - 2.0 * un * ny}};
  } else {
    g.velocity = {{v_w[0] - u[0], v_w[1] - u[1]}};
  }
  return g;
}

}  // namespace granflow::sph

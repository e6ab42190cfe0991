// The wall rule of the boundary particles (docs/sph.md Boundaries): no-slip, free-slip, the
// Coulomb wall sticking and sliding, the friction wall, and frame invariance.
#include "granflow/sph/wall_rule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace granflow;
using namespace granflow::sph;

namespace {
const Vec2 kUp{{0.0, 1.0}};  // a floor's inward normal
// σ_nt and σ_nn of a floor (n = ŷ, t = ẑ × n = −x̂): σ_nt = −σ_xy, σ_nn = σ_yy.
WallRule rule(WallSlip slip, double mu = 0.4, double slip_speed = 0.01) {
  return {slip, mu, 1.0 / slip_speed};
}
}  // namespace

TEST(SphWallRule, NoSlipMirrorsTheVelocityAndKeepsTheStress) {
  const GhostStress s{-100.0, -300.0, 40.0};
  const Vec2 u{{0.2, -0.05}}, vw{{0.1, 0.3}};
  const WallGhost g = wall_rule(rule(WallSlip::no_slip), s, 25.0, u, vw, kUp);
  // 2 v_w − ṽ with ṽ = v_w + u: the mean of material and ghost is the wall's velocity.
  EXPECT_DOUBLE_EQ(g.velocity[0], 0.1 - 0.2);
  EXPECT_DOUBLE_EQ(g.velocity[1], 0.3 + 0.05);
  EXPECT_EQ(g.stress.xx, s.xx);
  EXPECT_EQ(g.stress.yy, s.yy);
  EXPECT_EQ(g.stress.xy, s.xy);
}

TEST(SphWallRule, FreeSlipMirrorsTheNormalVelocityAndTheShear) {
  const GhostStress s{-100.0, -300.0, 40.0};
  const Vec2 u{{0.2, -0.05}}, vw{{0.0, 0.0}};
  const WallGhost g = wall_rule(rule(WallSlip::free_slip), s, 25.0, u, vw, kUp);
  EXPECT_DOUBLE_EQ(g.velocity[0], 0.2);   // tangential slip kept
  EXPECT_DOUBLE_EQ(g.velocity[1], 0.05);  // normal approach mirrored
  EXPECT_DOUBLE_EQ(g.stress.xy, -40.0);   // σ_nt → −σ_nt: no wall shear traction
  EXPECT_DOUBLE_EQ(g.stress.xx, -100.0);
  EXPECT_DOUBLE_EQ(g.stress.yy, -300.0);
}

TEST(SphWallRule, CoulombSticksBelowTheLimit) {
  // |σ_nt| = 40 < μ_w |σ_nn| = 0.4 × 300: the no-slip ghost.
  const GhostStress s{-100.0, -300.0, 40.0};
  const Vec2 u{{0.2, -0.05}}, vw{{0.0, 0.0}};
  const WallGhost c = wall_rule(rule(WallSlip::coulomb), s, 25.0, u, vw, kUp);
  const WallGhost n = wall_rule(rule(WallSlip::no_slip), s, 25.0, u, vw, kUp);
  EXPECT_EQ(c.velocity[0], n.velocity[0]);
  EXPECT_EQ(c.velocity[1], n.velocity[1]);
  EXPECT_EQ(c.stress.xy, n.stress.xy);
}

TEST(SphWallRule, CoulombSlidesAboveTheLimit) {
  // |σ_nt| = 200 > 0.4 × 300 = 120: the wall traction (mean of material and ghost) is the
  // limit with the material's sign, and the velocity is the free-slip one.
  const GhostStress s{-100.0, -300.0, 200.0};
  const Vec2 u{{0.2, -0.05}}, vw{{0.0, 0.0}};
  const WallGhost g = wall_rule(rule(WallSlip::coulomb), s, 25.0, u, vw, kUp);
  EXPECT_DOUBLE_EQ(0.5 * (s.xy + g.stress.xy), 120.0);  // σ_xy = −σ_nt, same sign as the material's
  EXPECT_DOUBLE_EQ(g.stress.yy, -300.0);                // the normal stress is untouched
  EXPECT_DOUBLE_EQ(g.stress.xx, -100.0);
  EXPECT_DOUBLE_EQ(g.velocity[0], 0.2);
  EXPECT_DOUBLE_EQ(g.velocity[1], 0.05);
  // No compression (σ_nn ≥ 0): no traction at all.
  const WallGhost t = wall_rule(rule(WallSlip::coulomb), {-100.0, 50.0, 10.0}, 0.0, u, vw, kUp);
  EXPECT_DOUBLE_EQ(t.stress.xy, -10.0);
  EXPECT_DOUBLE_EQ(t.velocity[1], 0.05);
}

TEST(SphWallRule, FrictionWallBrakesAStressFreeLayer) {
  // A stress-free layer (σ_nt = 0 of its own) sliding at u_t: the wall's traction
  // μ_w |σ_nn,w| clamp(u_t/slip speed) resists the slip; σ_nn,w = σ_nn + shift/2 on the wall line.
  const double mu = 0.4, vs = 0.01, shift = 60.0;
  const GhostStress s{-50.0, -200.0, 0.0};
  const double snn_w = -200.0 + 0.5 * shift;  // −170
  const Vec2 vw{{0.0, 0.0}};
  // Slow slip along +x: u_t = u·t = −u_x (t = −x̂); half the slip speed, half the traction.
  const Vec2 slow{{0.005, 0.0}};
  const WallGhost a = wall_rule(rule(WallSlip::friction, mu, vs), s, shift, slow, vw, kUp);
  const double tau = mu * -snn_w * std::clamp(-0.005 / vs, -1.0, 1.0);  // σ_nt of the wall
  EXPECT_DOUBLE_EQ(0.5 * (s.xy + a.stress.xy), -tau);                   // σ_xy = −σ_nt
  EXPECT_GT(0.5 * (s.xy + a.stress.xy), 0.0);  // on a floor: traction against +x slip
  EXPECT_DOUBLE_EQ(a.velocity[0], -0.005);     // sticks (below the cap): no-slip ghost
  // Fast slip of a layer with some shear of its own the same way: capped at μ_w |σ_nn,w|, the
  // wall slides (free-slip ghost velocity).
  const Vec2 fast{{0.5, -0.01}};
  const GhostStress sheared{-50.0, -200.0, 10.0};
  const WallGhost b = wall_rule(rule(WallSlip::friction, mu, vs), sheared, shift, fast, vw, kUp);
  EXPECT_DOUBLE_EQ(0.5 * (sheared.xy + b.stress.xy), mu * -snn_w);
  EXPECT_DOUBLE_EQ(b.velocity[0], 0.5);
  EXPECT_DOUBLE_EQ(b.velocity[1], 0.01);
  // The Coulomb wall would not brake it at all (its τ is the material's σ_nt = 0).
  const WallGhost c = wall_rule(rule(WallSlip::coulomb, mu, vs), s, shift, fast, vw, kUp);
  EXPECT_DOUBLE_EQ(c.stress.xy, 0.0);
}

TEST(SphWallRule, RotatingTheWallRotatesTheGhost) {
  // A wall at 30°: the same configuration rotated gives the rotated ghost (to round-off).
  const double th = std::numbers::pi / 6.0, c = std::cos(th), s = std::sin(th);
  const auto rot = [&](const Vec2& v) { return Vec2{{c * v[0] - s * v[1], s * v[0] + c * v[1]}}; };
  const auto rot_stress = [&](const GhostStress& a) {
    // R σ Rᵀ
    return GhostStress{c * c * a.xx - 2.0 * c * s * a.xy + s * s * a.yy,
                       s * s * a.xx + 2.0 * c * s * a.xy + c * c * a.yy,
                       c * s * (a.xx - a.yy) + (c * c - s * s) * a.xy};
  };
  const GhostStress st{-100.0, -300.0, 200.0};
  const Vec2 u{{0.2, -0.05}}, vw{{0.1, 0.02}};
  for (WallSlip slip :
       {WallSlip::no_slip, WallSlip::free_slip, WallSlip::coulomb, WallSlip::friction}) {
    const WallGhost flat = wall_rule(rule(slip), st, 30.0, u, vw, kUp);
    const WallGhost tilted = wall_rule(rule(slip), rot_stress(st), 30.0, rot(u), rot(vw), rot(kUp));
    const GhostStress want = rot_stress(flat.stress);
    const Vec2 v = rot(flat.velocity);
    EXPECT_NEAR(tilted.stress.xx, want.xx, 1e-9);
    EXPECT_NEAR(tilted.stress.yy, want.yy, 1e-9);
    EXPECT_NEAR(tilted.stress.xy, want.xy, 1e-9);
    EXPECT_NEAR(tilted.velocity[0], v[0], 1e-12);
    EXPECT_NEAR(tilted.velocity[1], v[1], 1e-12);
  }
}

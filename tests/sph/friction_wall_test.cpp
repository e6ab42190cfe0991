// Walls against a thin sliding layer (docs/sph.md Run-out sensitivity), the toe of the
// collapsing column: two particles thick, where the material's own stress — and so its shear
// strength — is only ≈ ρ g Δy.
// - A friction wall (sph.wall_slip = "friction") brakes it as a Coulomb block, dv/dt = −μ_w g:
//   the wall's shear traction is μ_w times the weight whatever the material's own shear; so
//   too a row one particle thick, its particles apart and without stress, as the toe's.
// - A free-slip wall with the wall-normal artificial viscosity (sph.wall_viscosity = "normal")
//   does not brake it: the full Monaghan term against the wall particles is a tangential drag.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "granflow/sph/scene_builders.hpp"
#include "granflow/sph/sph_solver.hpp"

using namespace granflow;
using namespace granflow::sph;

namespace {
constexpr double deg = std::numbers::pi / 180.0;
constexpr double g = 9.81;
constexpr double v0 = 0.5;        // initial sliding speed [m/s]
constexpr double duration = 0.1;  // [s]: the block loses μ_w g t = 0.17 m/s, it does not stop

struct Walls {
  bool traction = false;  // friction wall (else the Coulomb wall, or free-slip)
  bool free_slip = false;
  bool normal_viscosity = false;
  double alpha = 0.1;  // α_Π
  // The collapse's toe: one row, its particles 1.46 Δx apart, without stress.
  bool separated_row = false;
  // Wall friction below the material's (21.9°): the layer slides as a block instead of
  // shearing internally.
  double mu_w_deg = 10.0;
};

// Velocity lost by the layer (mean over its particles) after `duration`.
double velocity_loss(const Walls& w) {
  ColumnSceneSpec spec;
  spec.width = 0.1;
  spec.height = w.separated_row ? 0.005 : 0.01;  // Δx = 5 mm: 20 × 2 (or 20 × 1) particles
  spec.floor_length = 0.4;
  spec.particles_across_width = 20;
  spec.with_gate = false;
  spec.gravity = g;
  spec.k0 = 0.43;
  SphScene scene = build_column_scene(spec);
  for (auto& v : scene.velocity) v = {{v0, 0.0}};
  if (w.separated_row) {
    for (auto& x : scene.position) x[0] *= 1.46;
    for (auto& sigma : scene.stress) sigma = PlaneStress{};
  }
  SphParams p;
  p.density = spec.density;
  p.youngs_modulus = 5.84e6;
  p.material =
      make_drucker_prager(5.84e6, 0.3, 21.9 * deg, 0.0, 0.0, false, DilatancyPotential::matched);
  p.wall_slip = w.free_slip  ? WallSlip::free_slip
                : w.traction ? WallSlip::friction
                             : WallSlip::coulomb;
  p.wall_friction = std::tan(w.mu_w_deg * deg);
  p.wall_viscosity_normal = w.normal_viscosity;
  p.viscosity_alpha = w.alpha;
  p.threads = 1;
  SphSolver s(scene, p);
  while (s.time() < duration) s.step();
  EXPECT_FALSE(s.health_problem().has_value());
  double vx = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) vx += s.state().vx[i];
  return v0 - vx / static_cast<double>(s.size());
}

}  // namespace

TEST(SphFrictionWall, ThinLayerSlidesAsCoulombBlock) {
  const double expected = std::tan(Walls{}.mu_w_deg * deg) * g * duration;  // 0.173 m/s
  // The wall law alone (no artificial viscosity).
  const double loss = velocity_loss({.traction = true, .alpha = 0.0});
  // As used: with the wall-normal viscosity, α_Π = 0.1.
  const double loss_visc = velocity_loss({.traction = true, .normal_viscosity = true});
  const double loss_coulomb = velocity_loss({.alpha = 0.0});
  std::printf(
      "[friction wall] velocity loss %.4f m/s (Coulomb block %.4f); with the normal "
      "viscosity %.4f; Coulomb wall without traction %.4f\n",
      loss, expected, loss_visc, loss_coulomb);
  // 5 %: the regularisation below wall_slip_speed and the start-up transient of the stress.
  EXPECT_NEAR(loss / expected, 1.0, 0.05);
  // 15 %: the normal viscosity also damps the layer's vertical ringing on the floor, which
  // modulates the normal traction.
  EXPECT_NEAR(loss_visc / expected, 1.0, 0.15);
}

TEST(SphFrictionWall, SeparatedStressFreeRowSlidesAsCoulombBlock) {
  // The toe of the collapse at 51 across: a row one particle thick whose particles lie 1.46 Δx
  // apart (median) and carry no stress. On the friction wall with μ_w = 0.4, as in the case,
  // it loses μ_w g t like a block (0.39 m/s of 0.5 in 0.1 s): the row is not under-braked by
  // the wall for want of its own stress (the wall line's normal stress is the body-force
  // extrapolation's alone there).
  const double expected = 0.4 * g * duration;
  const double loss = velocity_loss(
      {.traction = true, .alpha = 0.0, .separated_row = true, .mu_w_deg = std::atan(0.4) / deg});
  const double loss_visc = velocity_loss({.traction = true,
                                          .normal_viscosity = true,
                                          .separated_row = true,
                                          .mu_w_deg = std::atan(0.4) / deg});
  std::printf(
      "[separated row] velocity loss %.4f m/s (Coulomb block %.4f); with the normal "
      "viscosity %.4f\n",
      loss, expected, loss_visc);
  EXPECT_NEAR(loss / expected, 1.0, 0.05);
  // The normal viscosity damps the row's ringing on the floor, which modulates the traction
  // (as for the two-row layer above; measured 0.87 of the block's loss).
  EXPECT_NEAR(loss_visc / expected, 1.0, 0.15);
}

TEST(SphFrictionWall, FreeSlipWithNormalViscosityDoesNotBrake) {
  const double loss = velocity_loss({.free_slip = true, .normal_viscosity = true});
  const double loss_full = velocity_loss({.free_slip = true});
  std::printf(
      "[free-slip wall] velocity loss %.5f m/s with the normal viscosity, %.4f m/s with "
      "the full viscosity (alpha 0.1)\n",
      loss, loss_full);
  // 1 % of v0: a free-slip wall exerts no tangential force.
  EXPECT_LT(std::abs(loss), 0.01 * v0);
}

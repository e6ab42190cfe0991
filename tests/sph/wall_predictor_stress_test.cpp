// The walls' slide rule in the step's first (kinematic) pass sees the material's stress σⁿ,
// not zeros: a layer sheared beyond the Coulomb limit of a low-friction wall slides in the
// velocity gradient as well as in the momentum pass (docs/sph.md Boundaries).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/sph/scene_builders.hpp"
#include "granflow/sph/sph_solver.hpp"

using namespace granflow;
using namespace granflow::sph;

namespace {
constexpr double deg = std::numbers::pi / 180.0;

// The largest |∂v_x/∂y| of the bottom row after one step of a layer sliding at v0 over a
// Coulomb wall (μ_w = tan 5°) with the shear stress σ_xy = τ σ_yy in every particle.
double bottom_shear_rate(double tau_ratio, double v0, double* spacing) {
  ColumnSceneSpec spec;
  spec.width = 0.1;
  spec.height = 0.02;  // 20 × 4 particles, Δx = 5 mm
  spec.floor_length = 0.4;
  spec.particles_across_width = 20;
  spec.with_gate = false;
  SphScene scene = build_column_scene(spec);
  for (auto& v : scene.velocity) v = {{v0, 0.0}};
  for (auto& s : scene.stress) s.xy = tau_ratio * s.yy;
  SphParams p;
  p.density = spec.density;
  p.youngs_modulus = 5.84e6;
  p.material =
      make_drucker_prager(5.84e6, 0.3, 21.9 * deg, 0.0, 0.0, false, DilatancyPotential::matched);
  p.wall_slip = WallSlip::coulomb;
  p.wall_friction = std::tan(5.0 * deg);
  p.threads = 1;
  SphSolver s(scene, p);
  s.step();
  *spacing = scene.spacing_y;
  double rate = 0.0;
  // The middle of the bottom row, away from the back wall and the layer's free end.
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.state().y[i] < scene.spacing_y && std::abs(s.state().x[i] - 0.05) < 0.02)
      rate = std::max(rate, std::abs(s.velocity_gradient()[i].xy));
  return rate;
}
}  // namespace

TEST(SphWallPredictorStress, CoulombWallSlidesInTheVelocityGradient) {
  const double v0 = 0.5;
  double dy = 0.0;
  // σ_xy = 0.3 |σ_yy| exceeds μ_w |σ_nn| = 0.087 |σ_yy|: the wall slides, its ghosts mirror
  // only the normal velocity, and a uniformly sliding layer has no shear rate at the wall.
  const double sliding = bottom_shear_rate(0.3, v0, &dy);
  // Unstressed layer: the wall sticks (no-slip ghosts), the shear rate is of order v0/Δy.
  const double sticking = bottom_shear_rate(0.0, v0, &dy);
  EXPECT_GT(sticking, 0.2 * v0 / dy);
  // 1 % of v0/Δy: the predictor's half kick with a⁰ (settling under gravity, the initial
  // stress) leaves the velocity field slightly non-uniform; a sticking wall gives ~ v0/Δy.
  EXPECT_LT(sliding, 0.01 * v0 / dy);
}

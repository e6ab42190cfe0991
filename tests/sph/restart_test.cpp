// save_state / load_state continue a run bit for bit (the pair list is rebuilt from the saved
// reference positions, so every sum is taken in the same order).
#include <gtest/gtest.h>

#include <numbers>
#include <sstream>

#include "granflow/sph/scene_builders.hpp"
#include "granflow/sph/sph_solver.hpp"

using namespace granflow;
using namespace granflow::sph;

namespace {
SphSolver make(bool drum, double stress_diffusion = 0.0) {
  const double deg = std::numbers::pi / 180.0;
  SphParams p;
  p.material = make_drucker_prager(5.84e6, 0.3, 21.9 * deg, 2.0 * deg, 0.0);
  p.threads = 1;
  p.stress_diffusion = stress_diffusion;
  if (drum) {
    DrumSceneSpec spec;
    spec.spacing = 0.008;
    p.angular_velocity = 6.0;
    p.spin_up_time = 0.01;
    return SphSolver(build_drum_scene(spec), p);
  }
  ColumnSceneSpec spec;
  spec.particles_across_width = 16;
  p.gate_removal_time = 0.004;  // removed during the run
  return SphSolver(build_column_scene(spec), p);
}

void check(bool drum, double stress_diffusion = 0.0) {
  SphSolver a = make(drum, stress_diffusion);
  for (int k = 0; k < 150; ++k) a.step();
  std::stringstream buf;
  BinaryWriter w(buf);
  a.save_state(w);
  for (int k = 0; k < 250; ++k) a.step();
  SphSolver b = make(drum, stress_diffusion);
  BinaryReader r(buf);
  b.load_state(r);
  for (int k = 0; k < 250; ++k) b.step();
  ASSERT_EQ(a.step_index(), b.step_index());
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.state().x, b.state().x);  // bit-identical (exact equality)
  EXPECT_EQ(a.state().vy, b.state().vy);
  EXPECT_EQ(a.state().syy, b.state().syy);
  EXPECT_EQ(a.state().rho, b.state().rho);
  EXPECT_EQ(a.plastic_strain(), b.plastic_strain());
  EXPECT_EQ(a.gate_present(), b.gate_present());
  EXPECT_GT(a.max_speed(), 0.0);
}
}  // namespace

TEST(SphRestart, ColumnWithGateRemovalIsBitIdentical) {
  check(false);
}
TEST(SphRestart, RotatingDrumIsBitIdentical) {
  check(true);
}
TEST(SphRestart, ColumnWithStressDiffusionIsBitIdentical) {
  check(false, 0.1);
}

TEST(SphRestart, TotalLagrangianBeamIsBitIdentical) {
  // A clamped elastic beam swinging (total-Lagrangian): the checkpoint carries F.
  const auto make_beam = [] {
    SphScene sc;
    const double dx = 0.005;
    sc.spacing_x = sc.spacing_y = dx;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 40; ++i) {
        const double x = (i + 0.5) * dx - 0.03, y = (j + 0.5) * dx;
        sc.position.push_back({{x, y}});
        sc.velocity.push_back({{0.0, x > 0.0 ? 2.0 * x : 0.0}});
        sc.stress.push_back({});
        sc.clamped.push_back(x < 0.0);
      }
    SphParams p;
    p.density = 1000.0;
    p.youngs_modulus = 2e6;
    p.material = make_drucker_prager(2e6, 0.3975, 0.0, 0.0, 0.0, true);
    p.gravity = {{0.0, 0.0}};
    p.artificial_stress = 0.0;
    p.total_lagrangian = true;
    p.threads = 1;
    return SphSolver(sc, p);
  };
  SphSolver a = make_beam();
  for (int k = 0; k < 150; ++k) a.step();
  std::stringstream buf;
  BinaryWriter w(buf);
  a.save_state(w);
  for (int k = 0; k < 250; ++k) a.step();
  SphSolver b = make_beam();
  BinaryReader r(buf);
  b.load_state(r);
  for (int k = 0; k < 250; ++k) b.step();
  EXPECT_EQ(a.state().y, b.state().y);  // bit-identical (exact equality)
  EXPECT_EQ(a.state().sxx, b.state().sxx);
  EXPECT_EQ(a.state().rho, b.state().rho);
  ASSERT_EQ(a.deformation_gradient().size(), b.deformation_gradient().size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.deformation_gradient()[i].xy, b.deformation_gradient()[i].xy);
    EXPECT_EQ(a.deformation_gradient()[i].yx, b.deformation_gradient()[i].yx);
  }
  EXPECT_GT(a.max_speed(), 0.0);
}

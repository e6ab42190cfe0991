// The pair loops run by chunks of rows with halos summed in chunk order (sph_solver.hpp), so a
// run gives the same bits on any number of threads, and a checkpoint written on one thread
// count continues bit for bit on another.
#include <gtest/gtest.h>

#include <numbers>
#include <sstream>

#include "granflow/sph/scene_builders.hpp"
#include "granflow/sph/sph_solver.hpp"

using namespace granflow;
using namespace granflow::sph;

namespace {
SphSolver make(bool drum, int threads, double stress_diffusion = 0.0) {
  const double deg = std::numbers::pi / 180.0;
  SphParams p;
  p.material = make_drucker_prager(5.84e6, 0.3, 21.9 * deg, 5.0 * deg, 0.0, false,
                                   DilatancyPotential::matched);
  p.threads = threads;
  p.wall_slip = WallSlip::friction;
  p.wall_viscosity_normal = true;
  p.density_filter_interval = 20;
  p.stress_diffusion = stress_diffusion;
  if (drum) {
    DrumSceneSpec spec;
    spec.spacing = 0.008;
    p.angular_velocity = 6.0;
    p.spin_up_time = 0.01;
    return SphSolver(build_drum_scene(spec), p);
  }
  ColumnSceneSpec spec;
  spec.particles_across_width = 30;
  p.gate_removal_time = 0.004;  // removed during the run: a rebuild inside a step
  return SphSolver(build_column_scene(spec), p);
}

void expect_same(const SphSolver& a, const SphSolver& b) {
  ASSERT_EQ(a.step_index(), b.step_index());
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.state().x, b.state().x);  // bit-identical (exact equality)
  EXPECT_EQ(a.state().y, b.state().y);
  EXPECT_EQ(a.state().vx, b.state().vx);
  EXPECT_EQ(a.state().rho, b.state().rho);
  EXPECT_EQ(a.state().sxx, b.state().sxx);
  EXPECT_EQ(a.state().sxy, b.state().sxy);
  EXPECT_EQ(a.plastic_strain(), b.plastic_strain());
}

void check_threads(bool drum, double stress_diffusion = 0.0) {
  SphSolver one = make(drum, 1, stress_diffusion), two = make(drum, 2, stress_diffusion),
            three = make(drum, 3, stress_diffusion);
  for (int k = 0; k < 1200; ++k) {
    one.step();
    two.step();
    three.step();
  }
  EXPECT_GT(one.rebuild_count(), 2);  // reordered during the run
  EXPECT_GT(one.max_speed(), 0.0);
  expect_same(one, two);
  expect_same(two, three);
}
}  // namespace

TEST(SphThreads, ColumnIsBitIdenticalOnOneTwoAndThreeThreads) {
  check_threads(false);
}
TEST(SphThreads, DrumIsBitIdenticalOnOneTwoAndThreeThreads) {
  check_threads(true);
}
TEST(SphThreads, ColumnWithStressDiffusionIsBitIdenticalOnOneTwoAndThreeThreads) {
  check_threads(false, 0.1);
}

TEST(SphThreads, CheckpointOfTwoThreadsContinuesOnThree) {
  SphSolver a = make(false, 2);
  for (int k = 0; k < 150; ++k) a.step();
  std::stringstream buf;
  BinaryWriter w(buf);
  a.save_state(w);
  for (int k = 0; k < 250; ++k) a.step();
  SphSolver b = make(false, 3);
  BinaryReader r(buf);
  b.load_state(r);
  for (int k = 0; k < 250; ++k) b.step();
  expect_same(a, b);
}

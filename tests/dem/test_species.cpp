// The species table (particles of equal radius, mass, rolling inertia and material share their
// pair constants): it is kept by value across list builds and reorders, and made anew when a
// particle of a new kind appears, so a particle added during a run gets its own constants.
#include <gtest/gtest.h>

#include "dem_test_util.hpp"

namespace granflow::dem::test {
namespace {

const Material kGrain{5.84e6, 0.3, 2700};
constexpr double kR = 1e-3;
constexpr double kDt = 1e-5;

/// Velocity change of the particle of radius 2R after one step, touching one of radius R.
template <int D>
Vec<D> big_particle_kick(DemSystem<D>& sys, std::uint32_t big_id) {
  const Vec<D> before = sys.particles().v[sys.index_of(big_id)];
  sys.step();
  return sys.particles().v[sys.index_of(big_id)] - before;
}

template <int D>
void check_new_species_added_after_steps() {
  // A row of radius-R particles drifting together (no contacts, no gravity): each step moves
  // them past skin / 2, so every step rebuilds the list and reorders with the table kept.
  auto a = make_system<D>(kGrain, frictional_contacts(0.4, 0.05, 0.3), kDt);
  a.settings().gravity = Vec<D>{};
  a.settings().reorder_interval = 1;
  const Vec<D> drift = v<D>(6.0, 0.0);
  for (int k = 0; k < 20; ++k) a.add_particle(v<D>(4 * kR * k, 0.0), kR, 0, drift);
  for (int s = 0; s < 5; ++s) a.step();
  ASSERT_GE(a.list_builds(), 5) << "the test needs list builds with reorders";

  // A particle of radius 2R added overlapping particle id 7 by 1 % of R, moving with it.
  const double overlap = 0.01 * kR;
  const Vec<D> partner = a.particles().x[a.index_of(7)];
  const Vec<D> big_x = partner + v<D>(0.0, 3 * kR - overlap);
  const std::uint32_t big_id = a.add_particle(big_x, 2 * kR, 0, drift);

  // The same pair alone, in a fresh system: its table is made with both radii from the start.
  auto b = make_system<D>(kGrain, frictional_contacts(0.4, 0.05, 0.3), kDt);
  b.settings().gravity = Vec<D>{};
  b.add_particle(partner, kR, 0, drift);
  const std::uint32_t big_id_b = b.add_particle(big_x, 2 * kR, 0, drift);

  const Vec<D> kick_a = big_particle_kick(a, big_id);
  const Vec<D> kick_b = big_particle_kick(b, big_id_b);
  ASSERT_GT(norm(kick_b), 0.0) << "the pair must touch";
  // Constants of radius R for the new particle would give R* = R/2 instead of 2R/3 and the
  // mass of the small one: a kick off by tens of per cent.
  EXPECT_NEAR(norm(kick_a - kick_b) / norm(kick_b), 0.0, 1e-12) << "D " << D;
}

TEST(SpeciesTable, NewRadiusAddedAfterStepsGetsItsOwnConstants2D) {
  check_new_species_added_after_steps<2>();
}

TEST(SpeciesTable, NewRadiusAddedAfterStepsGetsItsOwnConstants3D) {
  check_new_species_added_after_steps<3>();
}

}  // namespace
}  // namespace granflow::dem::test

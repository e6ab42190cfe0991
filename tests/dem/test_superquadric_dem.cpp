// Shaped grains in 3D in the engine (docs/dem.md "Shaped grains"): the sphere limit of the whole
// force against the sphere kernel, a free asymmetric top's energy and angular momentum, a
// spheroid coming to rest on a floor with its long axis horizontal, and the pair force seen from
// either grain.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "dem_test_util.hpp"
#include "granflow/core/binary_io.hpp"
#include "granflow/dem/shape/rigid_rotation.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

namespace {

std::string g3(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

Quaternion orientation(const DemSystem<3>& sys, std::size_t i) {
  const auto& q = sys.particles().q[i];
  return Quaternion{q[0], q[1], q[2], q[3]};
}

Vec3 principal_moments(const DemSystem<3>& sys, std::size_t i) {
  const Vec3& inv = sys.particles().inv_ip[i];
  return Vec3{{1.0 / inv[0], 1.0 / inv[1], 1.0 / inv[2]}};
}

/// Rods of one length (n1 = 2, n2 = 20, c = 4.5 mm) under gravity, Δt = 2 µs, one thread.
DemSettings<3> walled_slab_settings() {
  DemSettings<3> s;
  s.time_step = 2e-6;
  s.threads = 1;
  s.skin = 2e-4;
  s.gravity = v<3>(0.0, -9.81, 0.0);
  s.shaped = true;
  s.grain = Superquadric::make(1.0, 1.0, 1.0, 2.0, 20.0);
  s.grain_half_length = 4.5e-3;
  return s;
}

/// The material and the walls of a small slab: floor, x in [0, 12 mm], z in [0, 10 mm].
void add_walled_slab(DemSystem<3>& sys) {
  sys.add_material({1e8, 0.3, 2500});
  const ContactSettings c = frictional_contacts(0.4, 0.05, 0.3);
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, {kInf, 0.0, 0.0}, c);
  WallSet<3> w;
  for (auto [p, n] : {std::pair{v<3>(0, 0, 0), v<3>(0, 1, 0)},
                      {v<3>(0, 0, 0), v<3>(1, 0, 0)},
                      {v<3>(0.012, 0, 0), v<3>(-1, 0, 0)},
                      {v<3>(0, 0, 0), v<3>(0, 0, 1)},
                      {v<3>(0, 0, 0.01), v<3>(0, 0, -1)}}) {
    PlaneWall<3> pl;
    pl.point = p;
    pl.normal = n;
    w.add_plane(pl);
  }
  sys.set_walls(w);
}

}  // namespace

// The sphere limit of the whole contact (n1 = n2 = 2, a = b = c): two spheres and a sphere on
// the floor, with sliding, spin and rolling resistance, as superquadrics and as spheres: forces
// and torques to 1e-9 relative after each of 200 steps from the same state; the same mass and
// moments to 1e-12.
TEST(SuperquadricDem, SphereLimitMatchesSphereKernel) {
  const ContactSettings c = frictional_contacts(0.4, 0.1, 0.5);
  const Superquadric ball = Superquadric::make(1.0, 1.0, 1.0, 2.0, 2.0);
  auto spheres = grain_system(false, ball, c, 2e-6);
  auto shaped = grain_system(true, ball, c, 2e-6);
  spheres.set_walls(floor_walls<3>());
  shaped.set_walls(floor_walls<3>());
  for (auto* sys : {&spheres, &shaped}) {
    sys->add_particle(v<3>(0.0, 0.00099, 0.0), 1e-3, 0, v<3>(0.05, -0.02, 0.01),
                      v<3>(5.0, -10.0, 30.0));
    sys->add_particle(v<3>(0.0019, 0.0012, 0.0008), 1.2e-3, 0, v<3>(-0.1, 0.0, -0.02),
                      v<3>(-20.0, 8.0, -50.0));
  }
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(shaped.particles().m[i] / spheres.particles().m[i], 1.0, 1e-12);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(shaped.particles().inv_ip[i][k] / spheres.particles().inv_i[i], 1.0, 1e-12);
  }
  bool pair_touched = false, wall_touched = false;
  double worst_f = 0.0, worst_t = 0.0;
  for (int k = 0; k < 200; ++k) {
    spheres.step();
    shaped.step();
    const auto& p = spheres.particles();
    const auto& q = shaped.particles();
    for (std::size_t i = 0; i < 2; ++i) {
      const double fs = norm(p.f[i]) + 1e-30, ts = norm(p.t[i]) + 1e-30;
      const double df = norm(p.f[i] - q.f[i]) / fs, dt = norm(p.t[i] - q.t[i]) / (ts + fs * 1e-3);
      worst_f = std::max(worst_f, df);
      worst_t = std::max(worst_t, dt);
      EXPECT_LE(df, 1e-9) << "step " << k << " particle " << i;
      EXPECT_LE(dt, 1e-9) << "step " << k << " particle " << i;
    }
    pair_touched = pair_touched || norm(p.f[1]) > 0.0;  // particle 1 touches no wall
    wall_touched = wall_touched || spheres.contact_stats().contacts > (norm(p.f[1]) > 0.0);
  }
  EXPECT_TRUE(pair_touched);
  EXPECT_TRUE(wall_touched);
  EXPECT_EQ(shaped.shape_solve_stats().fallbacks, 0);
  RecordProperty("worst_force_difference", g3(worst_f));
  RecordProperty("worst_torque_difference", g3(worst_t));
}

// A free asymmetric top (a = 1, b = 0.6, c = 3 scaled by R = 1 mm, blockiness 2 and 8), no
// contact, no gravity, turning mostly about its intermediate axis x (the unstable one: it
// tumbles): over 10^4 steps of 2e-5 s the rotational energy and the world angular momentum stay
// within 1e-6 (relative) of their start, the orientation stays a unit quaternion, and the grain has
// turned over.
TEST(SuperquadricDem, FreeTumblingGrainConservesEnergyAndAngularMomentum) {
  auto sys = grain_system(true, Superquadric::make(1.0, 0.6, 3.0, 2.0, 8.0),
                          frictional_contacts(0.4, 0.0, 0.5), 2e-5);
  sys.add_particle(v<3>(0.0, 0.0, 0.0), 1e-3, 0, v<3>(0.0, 0.0, 0.0), v<3>(40.0, 1.0, 2.0));
  const Vec3 ip = principal_moments(sys, 0);
  const Vec3 l0 = angular_momentum(orientation(sys, 0), sys.particles().w[0], ip);
  const double e0 = sys.rotational_energy();
  double worst_e = 0.0, worst_l = 0.0, lowest_axis_y = 1.0;
  for (int k = 0; k < 10000; ++k) {
    sys.step();
    const Quaternion q = orientation(sys, 0);
    const Vec3 l = angular_momentum(q, sys.particles().w[0], ip);
    worst_e = std::max(worst_e, std::abs(sys.rotational_energy() / e0 - 1.0));
    worst_l = std::max(worst_l, norm(l - l0) / norm(l0));
    lowest_axis_y = std::min(lowest_axis_y, q.rotate(Vec3{{1.0, 0.0, 0.0}})[0]);
    ASSERT_NEAR(q.norm(), 1.0, 1e-14);
  }
  EXPECT_LT(worst_e, 1e-6);
  EXPECT_LT(worst_l, 1e-6);
  EXPECT_LT(lowest_axis_y, 0.0);  // the body x axis has turned over: it tumbles
  EXPECT_EQ(norm(sys.particles().x[0]), 0.0);
  RecordProperty("energy_error", g3(worst_e));
  RecordProperty("momentum_error", g3(worst_l));
}

// A prolate spheroid (a = b = R = 2 mm, c = 2R) released tilted by 40° with its tip 0.2 mm above
// a floor, under gravity, μ_s = 0.4, μ_r = 0.05, e = 0.3: it rocks, and after 0.6 s it lies at
// rest with its long axis horizontal (|ẑ_body · ŷ| < 0.01, what the rolling resistance can hold),
// its centre a height a above the floor (within 1 % of a), the state of least potential energy.
TEST(SuperquadricDem, TiltedSpheroidComesToRestWithItsLongAxisHorizontal) {
  const double r = 2e-3, tilt = 40.0 * M_PI / 180.0;
  auto sys = grain_system(true, Superquadric::make(1.0, 1.0, 2.0, 2.0, 2.0),
                          frictional_contacts(0.4, 0.05, 0.3), 2e-6);
  sys.settings().gravity = v<3>(0.0, -9.81, 0.0);
  sys.set_walls(floor_walls<3>());
  // The lowest point of the tilted spheroid: h(−ŷ) of the body.
  const Quaternion q0 = Quaternion::about_axis(0, tilt);
  const Superquadric g = Superquadric::make(r, r, 2.0 * r, 2.0, 2.0);
  Vec3 pt;
  const double below = g.support(q0.rotate_inverse(Vec3{{0.0, -1.0, 0.0}}), pt);
  sys.add_particle(v<3>(0.0, below + 2e-4, 0.0), r, 0);
  sys.particles_mutable().q[0] = {q0.w, q0.x, q0.y, q0.z};
  const int steps = static_cast<int>(0.6 / 2e-6);
  for (int k = 0; k < steps; ++k) sys.step();
  const auto& p = sys.particles();
  const Vec3 axis = orientation(sys, 0).rotate(Vec3{{0.0, 0.0, 1.0}});
  EXPECT_LT(std::abs(axis[1]), 0.01);
  EXPECT_NEAR(p.x[0][1] / r, 1.0, 0.01);
  EXPECT_LT(norm(p.v[0]), 1e-5);
  EXPECT_LT(norm(p.w[0]), 1e-3);
  EXPECT_EQ(sys.shape_solve_stats().unresolved, 0);
  RecordProperty("axis_y", g3(axis[1]));
  RecordProperty("height_over_a", g3(p.x[0][1] / r));
}

// Two overlapping paper rods (n1 = 2, n2 = 20, c = 8 a) at general orientations, moving and
// turning. With a full list each grain's row computes the pair itself: the two forces are
// opposite to 1e-13 (the geometry is solved from the grain of lower id, the same bits from
// either row; the law's sums differ in order only). Added in the
// other order (the ids swapped, so the other grain solves), the forces are the same to 1e-9.
TEST(SuperquadricDem, PairForceIsTheSameFromEitherGrain) {
  const ContactSettings c = frictional_contacts(0.4, 0.05, 0.5);
  const Superquadric rod = Superquadric::make(1.0, 1.0, 8.0, 2.0, 20.0);
  const double r = 1e-3;
  const Quaternion qa = Quaternion::from_axis_angle(Vec3{{0.6, 0.0, 0.8}}, 0.7);
  const Quaternion qb = Quaternion::from_axis_angle(Vec3{{0.0, 1.0, 0.0}}, 1.3);
  const Vec3 xa = v<3>(0.0, 0.0, 0.0), xb = v<3>(0.0019, 0.0004, 0.0015);
  Vec3 f_ab[2], t_ab[2];
  for (int order = 0; order < 2; ++order) {
    auto sys = grain_system(true, rod, c, 1e-6, ListMode::Full);
    for (int k = 0; k < 2; ++k) {
      const bool a = (k == 0) == (order == 0);
      sys.add_particle(a ? xa : xb, r, 0, a ? v<3>(0.01, -0.02, 0.0) : v<3>(-0.03, 0.0, 0.01),
                       a ? v<3>(3.0, 0.0, -2.0) : v<3>(0.0, 5.0, 1.0));
      const Quaternion& q = a ? qa : qb;
      sys.particles_mutable().q[k] = {q.w, q.x, q.y, q.z};
    }
    sys.step();
    const auto& p = sys.particles();
    const std::size_t ia = sys.index_of(order == 0 ? 0 : 1), ib = sys.index_of(order == 0 ? 1 : 0);
    const double fs = norm(p.f[ia]);
    ASSERT_GT(fs, 0.0);
    EXPECT_LE(norm(p.f[ia] + p.f[ib]), 1e-13 * fs);
    f_ab[order] = p.f[ia];
    t_ab[order] = p.t[ia];
  }
  EXPECT_LE(norm(f_ab[0] - f_ab[1]), 1e-9 * norm(f_ab[0]));
  EXPECT_LE(norm(t_ab[0] - t_ab[1]), 1e-9 * norm(t_ab[0]));
}

// Restart of 3D rods of one length (n1 = 2, n2 = 20, c = 4.5 mm for both radii) falling into a
// small walled slab: save_state / load_state after 2500 steps, then 2500 more steps: positions,
// velocities, angular velocities and orientations bit for bit.
TEST(SuperquadricDem, RodRestartIsBitIdentical) {
  auto make = [] {
    DemSystem<3> sys(walled_slab_settings());
    add_walled_slab(sys);
    return sys;
  };
  DemSystem<3> a = make();
  for (int k = 0; k < 6; ++k) {
    const double r = k % 2 == 0 ? 1e-3 : 1.4e-3;
    a.add_particle(v<3>(0.002 + 0.004 * (k % 3), 0.00145 + 0.003 * (k / 3), 0.005), r, 0,
                   v<3>(0.0, -0.2, 0.0), v<3>(0.0, 0.0, 3.0 * (k - 2)));
    const Quaternion q = Quaternion::from_axis_angle(Vec3{{0.6, 0.8, 0.0}}, 0.02 * (k - 2));
    a.particles_mutable().q[k] = {q.w, q.x, q.y, q.z};
  }
  for (int k = 0; k < 2500; ++k) a.step();
  std::stringstream buf;
  BinaryWriter w(buf);
  a.save_state(w);
  DemSystem<3> b = make();
  BinaryReader r(buf);
  b.load_state(r);
  for (int k = 0; k < 2500; ++k) {
    a.step();
    b.step();
  }
  ASSERT_NO_FATAL_FAILURE(expect_identical_state(a, b));
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.particles().w[i], b.particles().w[i]);
    EXPECT_EQ(a.particles().q[i], b.particles().q[i]);
  }
  EXPECT_GT(a.contact_stats().contacts, 0u);
  EXPECT_EQ(a.shape_solve_stats().unresolved, 0);
}

// The box-filtered list misses no contact: twelve rods of one length (c = 4.5 mm, radii 1 and
// 1.4 mm, tilted, spinning) falling into a walled slab, with the list built when a grain's
// surface may have moved skin/2, against the same system with the list rebuilt every step:
// the forces agree to 1e-6 of the largest over 3000 steps (a contact left out would differ by
// its whole force), and the first keeps far fewer list builds.
TEST(SuperquadricDem, BoxFilteredListMissesNoContact) {
  auto make = [] {
    DemSettings<3> s = walled_slab_settings();
    s.reorder_interval = 0;
    DemSystem<3> sys(s);
    add_walled_slab(sys);
    for (int k = 0; k < 12; ++k) {
      const double r = k % 2 == 0 ? 1e-3 : 1.4e-3;
      sys.add_particle(v<3>(0.002 + 0.004 * (k % 3), 0.00145 + 0.003 * (k / 3), 0.005), r, 0,
                       v<3>(0.01 * (k % 3 - 1), -0.2, 0.0), v<3>(1.0, -2.0, 5.0 * (k - 6)));
      const Quaternion q = Quaternion::from_axis_angle(Vec3{{0.6, 0.8, 0.0}}, 0.02 * (k - 6));
      sys.particles_mutable().q[k] = {q.w, q.x, q.y, q.z};
    }
    return sys;
  };
  DemSystem<3> lazy = make(), eager = make();
  double worst = 0.0, largest = 0.0;
  for (int k = 0; k < 3000; ++k) {
    eager.force_rebuild(false);
    lazy.step();
    eager.step();
    for (std::size_t i = 0; i < lazy.size(); ++i) {
      largest = std::max(largest, norm(eager.particles().f[i]));
      worst = std::max(worst, norm(lazy.particles().f[i] - eager.particles().f[i]));
    }
  }
  EXPECT_GT(largest, 0.0);
  EXPECT_LE(worst, 1e-6 * largest);
  EXPECT_LT(lazy.list_builds(), eager.list_builds() / 10);
  EXPECT_GT(lazy.contact_stats().pair_contacts, 0u);
  RecordProperty("force_difference", g3(worst / largest));
  RecordProperty("list_builds", std::to_string(lazy.list_builds()));
}

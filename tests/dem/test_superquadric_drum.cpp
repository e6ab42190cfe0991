// Shaped grains in the rotating drum (docs/dem.md "Shaped grains", farthest_from_axis.hpp): the
// sphere and circle limits of the drum contact against the sphere and disk kernels, the farthest
// point from the axis against a brute-force search over the surface, a rod along z lying on the
// wall against its 2D section, a short run of rods in a turning drum, and their packing there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dem_test_util.hpp"
#include "granflow/dem/packing.hpp"
#include "granflow/dem/shape/quaternion.hpp"
#include "granflow/dem/shape/superellipse_contact.hpp"
#include "granflow/dem/shape/superquadric_contact.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

namespace {

std::string g3(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

template <int D>
WallSet<D> drum_walls(double radius, double omega) {
  WallSet<D> w;
  DrumWall d;
  d.present = true;
  d.radius = radius;
  d.omega = omega;
  w.set_drum(d);
  return w;
}

/// The point at distance rho from the axis and angle phi (z = 0.005 in 3D).
template <int D>
Vec<D> at_polar(double rho, double phi) {
  return v<D>(rho * std::cos(phi), rho * std::sin(phi), 0.005);
}

/// The angle between two points at distances r1, r2 from the axis that puts them `d` apart.
double angle_apart(double r1, double r2, double d) {
  return std::acos((r1 * r1 + r2 * r2 - d * d) / (2.0 * r1 * r2));
}

Quaternion random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Quaternion{n(rng), n(rng), n(rng), n(rng)}.normalized();
}

/// The largest distance from the z axis of the placed grain's surface, by brute force: the
/// surface points p = e / G(e) (G the gauge, degree-one homogeneous) along 40 000 ray directions
/// e from the centre (a Fibonacci sphere), then a compass search on the ray direction from the
/// best, its step halved from 0.02 down to 1e-11.
double farthest_by_brute_force(const PlacedGrain& g) {
  const Superquadric& s = *g.shape;
  auto distance = [&](const Vec3& e) {
    const Vec3 p = g.centre + g.orientation.rotate(e / s.gauge(e));
    return std::hypot(p[0], p[1]);
  };
  constexpr int kRays = 40000;
  const double turn = M_PI * (3.0 - std::sqrt(5.0));
  Vec3 best_e{{0.0, 0.0, 1.0}};
  double best = distance(best_e);
  for (int k = 0; k < kRays; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / kRays, rho = std::sqrt(1.0 - z * z);
    const Vec3 e{{rho * std::cos(k * turn), rho * std::sin(k * turn), z}};
    const double d = distance(e);
    if (d > best) {
      best = d;
      best_e = e;
    }
  }
  for (double step = 0.02; step > 1e-11; step *= 0.5) {
    for (bool moved = true; moved;) {
      moved = false;
      const Vec3 helper = std::abs(best_e[0]) < 0.6 ? Vec3{{1.0, 0.0, 0.0}} : Vec3{{0.0, 1.0, 0.0}};
      Vec3 t1 = cross(best_e, helper);
      t1 = t1 / norm(t1);
      const Vec3 t2 = cross(best_e, t1);
      for (const Vec3& t : {t1, -1.0 * t1, t2, -1.0 * t2}) {
        Vec3 e = best_e + step * t;
        e = e / norm(e);
        const double d = distance(e);
        if (d > best) {
          best = d;
          best_e = e;
          moved = true;
        }
      }
    }
  }
  return best;
}

}  // namespace

// The sphere limit of the drum contact (n1 = n2 = 2, a = b = c): two spheres pressed on the wall
// of a drum of radius 20 mm turning at 5 rad/s, under gravity, sliding, spinning, rolling
// resistance on, as superquadrics and as spheres: forces and torques to 1e-9 relative after each of
// 200 steps from the same state (the contact point and the drum's velocity there are the sphere
// kernel's).
TEST(SuperquadricDrum, SphereLimitMatchesSphereKernel) {
  const ContactSettings c = frictional_contacts(0.4, 0.1, 0.5);
  const Superquadric ball = Superquadric::make(1.0, 1.0, 1.0, 2.0, 2.0);
  const double radius = 0.02, r1 = 1e-3, r2 = 1.2e-3;
  const double rho1 = radius - 0.99 * r1, rho2 = radius - 0.99 * r2;
  const double phi2 = -0.5 * M_PI + angle_apart(rho1, rho2, 0.98 * (r1 + r2));
  auto spheres = grain_system(false, ball, c, 2e-6);
  auto shaped = grain_system(true, ball, c, 2e-6);
  for (auto* sys : {&spheres, &shaped}) {
    sys->settings().gravity = v<3>(0.0, -9.81, 0.0);
    sys->set_walls(drum_walls<3>(radius, 5.0));
    sys->add_particle(at_polar<3>(rho1, -0.5 * M_PI), r1, 0, v<3>(0.05, -0.02, 0.01),
                      v<3>(5.0, -10.0, 30.0));
    sys->add_particle(at_polar<3>(rho2, phi2), r2, 0, v<3>(-0.1, 0.0, -0.02),
                      v<3>(-20.0, 8.0, -50.0));
  }
  double worst_f = 0.0, worst_t = 0.0, peak[2] = {0.0, 0.0};
  std::size_t most_on_wall = 0;
  std::int64_t wall_contacts = 0;
  for (int k = 0; k < 200; ++k) {
    spheres.step();
    shaped.step();
    const auto& p = spheres.particles();
    const auto& q = shaped.particles();
    for (std::size_t i = 0; i < 2; ++i) {
      // Relative to the largest force of the particle so far: a contact about to open has a
      // tiny force, whose relative round-off (of δ = |P| − R, the difference of two radii) grows.
      peak[i] = std::max(peak[i], norm(p.f[i]));
      const double fs = peak[i] + 1e-30, ts = norm(p.t[i]) + 1e-30;
      const double df = norm(p.f[i] - q.f[i]) / fs, dt = norm(p.t[i] - q.t[i]) / (ts + fs * 1e-3);
      worst_f = std::max(worst_f, df);
      worst_t = std::max(worst_t, dt);
      EXPECT_LE(df, 1e-9) << "step " << k << " particle " << i;
      EXPECT_LE(dt, 1e-9) << "step " << k << " particle " << i;
    }
    const ContactStats st = spheres.contact_stats();
    most_on_wall = std::max(most_on_wall, st.contacts - st.pair_contacts);
    wall_contacts += static_cast<std::int64_t>(st.contacts - st.pair_contacts);
  }
  EXPECT_EQ(most_on_wall, 2u);  // both spheres on the wall
  EXPECT_GT(spheres.contact_stats().pair_contacts + wall_contacts, 0u);
  const ShapeSolveStats st = shaped.shape_solve_stats();
  EXPECT_GE(st.solves, wall_contacts);  // the drum contacts are counted too
  EXPECT_EQ(st.fallbacks, 0);
  EXPECT_EQ(st.unresolved, 0);
  RecordProperty("worst_force_difference", g3(worst_f));
  RecordProperty("worst_torque_difference", g3(worst_t));
}

// The same for the 2D section: circles in the turning drum against the disk kernel, to 1e-9.
TEST(SuperquadricDrum, CircleLimitMatchesDiskKernel) {
  const ContactSettings c = frictional_contacts(0.4, 0.1, 0.5);
  const double radius = 0.02, r1 = 1e-3, r2 = 1.2e-3;
  const double rho1 = radius - 0.99 * r1, rho2 = radius - 0.99 * r2;
  const double phi2 = -0.5 * M_PI + angle_apart(rho1, rho2, 0.98 * (r1 + r2));
  auto make = [&](bool shaped) {
    DemSettings<2> s;
    s.time_step = 2e-6;
    s.threads = 1;
    s.skin = 1e-4;
    s.gravity = v<2>(0.0, -9.81);
    s.shaped = shaped;
    s.section = Superellipse::make(1.0, 1.0, 2.0);
    DemSystem<2> sys(s);
    sys.add_material({1e8, 0.3, 2500});
    sys.set_pair_settings(0, 0, c);
    sys.set_wall_settings(0, {kInf, 0.0, 0.0}, c);
    sys.set_walls(drum_walls<2>(radius, 5.0));
    sys.add_particle(at_polar<2>(rho1, -0.5 * M_PI), r1, 0, v<2>(0.05, -0.02), 30.0);
    sys.add_particle(at_polar<2>(rho2, phi2), r2, 0, v<2>(-0.1, 0.0), -50.0);
    return sys;
  };
  DemSystem<2> disks = make(false), shaped = make(true);
  double peak[2] = {0.0, 0.0};
  std::size_t most_on_wall = 0;
  for (int k = 0; k < 200; ++k) {
    disks.step();
    shaped.step();
    const auto& p = disks.particles();
    const auto& q = shaped.particles();
    for (std::size_t i = 0; i < 2; ++i) {
      peak[i] = std::max(peak[i], norm(p.f[i]));
      const double fs = peak[i] + 1e-30, ts = std::abs(p.t[i]) + 1e-30;
      EXPECT_LE(norm(p.f[i] - q.f[i]), 1e-9 * fs) << "step " << k << " particle " << i;
      EXPECT_LE(std::abs(p.t[i] - q.t[i]), 1e-9 * (ts + fs * 1e-3))
          << "step " << k << " particle " << i;
    }
    const ContactStats st = disks.contact_stats();
    most_on_wall = std::max(most_on_wall, st.contacts - st.pair_contacts);
  }
  EXPECT_EQ(most_on_wall, 2u);
  EXPECT_EQ(shaped.shape_solve_stats().fallbacks, 0);
}

// The farthest point from the axis against the brute-force search (farthest_by_brute_force), for
// ellipsoids, the paper's rods (n1 = 2, n2 = 20, c = 8a), circular rods (n1 = 20, n2 = 2), a
// blocky grain (n1 = 4, n2 = 8) and a general one, 60 random orientations and placements each in
// a drum of radius 50 mm (the centre 0.3 to 1 bounding radius inside the wall), and the special
// placements: the axis along z exactly, a face or a corner towards the wall; the axis in the x–y
// plane along the wall (a chord: its two ends are farthest) and along the radius. The distance
// agrees to 1e-9 of the bounding radius (both are distances of surface points: neither can exceed
// the true largest); the contact point lies on the surface (G = 1 to 1e-12) and the normal is
// minus the radial unit vector there, in x–y; at most 1 % of the searches fall back.
TEST(SuperquadricDrum, FarthestPointMatchesBruteForce) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double mm = 1e-3, drum = 0.05;
  const std::vector<Superquadric> shapes = {
      Superquadric::make(1.0 * mm, 0.6 * mm, 1.7 * mm, 2.0, 2.0),
      Superquadric::make(0.8 * mm, 0.8 * mm, 6.4 * mm, 2.0, 20.0),
      Superquadric::make(0.8 * mm, 0.8 * mm, 6.4 * mm, 20.0, 2.0),
      Superquadric::make(1.0 * mm, 0.7 * mm, 0.4 * mm, 4.0, 8.0),
      Superquadric::make(0.8 * mm, 1.1 * mm, 0.9 * mm, 3.5, 2.7)};
  double worst = 0.0;
  int cases = 0, fallbacks = 0, iterations = 0;
  for (const Superquadric& s : shapes) {
    std::vector<std::pair<Quaternion, Vec3>> placements;
    for (int k = 0; k < 60; ++k) {
      const double rho = drum - s.rb * (0.3 + 0.7 * u01(rng)), phi = 2.0 * M_PI * u01(rng);
      placements.push_back({random_rotation(rng), at_polar<3>(rho, phi)});
    }
    for (double turn : {0.0, 0.3, 0.25 * M_PI})  // axis along z: face, between, corner
      for (double phi : {-0.5 * M_PI, 0.7})
        placements.push_back({Quaternion::about_axis(2, turn), at_polar<3>(drum - s.a, phi)});
    // Axis in the x–y plane: along the wall (a chord: both ends farthest), and radial.
    const Quaternion along_x = Quaternion::about_axis(1, 0.5 * M_PI);
    const Quaternion along_y = Quaternion::about_axis(0, 0.5 * M_PI);
    placements.push_back({along_y, at_polar<3>(drum - 2.0 * s.a, 0.0)});
    placements.push_back({along_x, at_polar<3>(drum - 2.0 * s.a, -0.5 * M_PI)});
    placements.push_back({along_x, at_polar<3>(drum - s.rb, 0.0)});
    placements.push_back({along_y, at_polar<3>(drum - s.rb, -0.5 * M_PI)});
    for (const auto& [q, x] : placements) {
      const PlacedGrain g{&s, x, q};
      const double rho_c = std::hypot(x[0], x[1]);
      const GrainContact c = superquadric_cylinder_contact(g, rho_c);  // always touching
      ASSERT_TRUE(c.touching);
      ASSERT_TRUE(c.resolved);
      const double found = rho_c + c.overlap, brute = farthest_by_brute_force(g);
      EXPECT_NEAR(found, brute, 1e-9 * s.rb) << "case " << cases;
      worst = std::max(worst, std::abs(found - brute) / s.rb);
      EXPECT_NEAR(s.gauge(q.rotate_inverse(c.arm_i)), 1.0, 1e-12) << "case " << cases;
      const Vec3 p = x + c.arm_i;
      const double rho = std::hypot(p[0], p[1]);
      EXPECT_NEAR(rho, found, 1e-15 * drum);
      EXPECT_EQ(c.normal[2], 0.0);
      EXPECT_NEAR(c.normal[0], -p[0] / rho, 1e-14);
      EXPECT_NEAR(c.normal[1], -p[1] / rho, 1e-14);
      fallbacks += c.fallback ? 1 : 0;
      iterations += c.iterations;
      ++cases;
    }
  }
  EXPECT_LE(fallbacks, cases / 100);  // the regula falsi places nearly all
  RecordProperty("worst_distance_difference", g3(worst));
  RecordProperty("fallbacks", std::to_string(fallbacks) + " of " + std::to_string(cases));
  RecordProperty("iterations_per_contact", g3(static_cast<double>(iterations) / cases));
}

// The paper's rod (a = b = 0.8 mm, c = 25 mm, n1 = 2, n2 = 20) along z, lying on the wall of a
// drum of radius 125 mm, turned about its axis by 0 (a face towards the wall), 0.3 and π/4 (a
// corner), at the bottom and on the side: the overlap and the contact point are its 2D section's
// (section_circle_contact) to 1e-12 of a (face down at the bottom, either corner), the contact
// point lies in the rod's middle plane and the normal is radial, in x–y. Face down at the bottom,
// the contact is towards a corner, deeper than the face's middle by 1/4 to 1 of the sagitta a²/2R
// of the drum over the half face (about 1/2: where the face's curvature reaches the drum's, 3/4 of
// the way out). In the engine (frictionless, elastic, the drum still), the force on the rod lies
// along the contact's normal, radial at the contact point, with no z part.
TEST(SuperquadricDrum, RodAlongZOnTheWallMatchesItsSection) {
  const double a = 0.8e-3, c_half = 25e-3, drum = 0.125;
  const Superquadric rod = Superquadric::make(a, a, c_half, 2.0, 20.0);
  const Superellipse section = Superellipse::make(a, a, 20.0);
  for (double turn : {0.0, 0.3, 0.25 * M_PI})
    for (double phi : {-0.5 * M_PI, -0.5 * M_PI + 0.4}) {
      const double rho_c = drum - 0.99 * a;
      const Vec3 x{{rho_c * std::cos(phi), rho_c * std::sin(phi), 0.02}};
      const GrainContact c3 = superquadric_cylinder_contact(
          PlacedGrain{&rod, x, Quaternion::about_axis(2, turn)}, drum);
      const SectionContact c2 =
          section_circle_contact(PlacedSection(&section, Vec2{{x[0], x[1]}}, turn), drum);
      ASSERT_TRUE(c3.touching && c2.touching);
      EXPECT_NEAR(c3.overlap, c2.overlap, 1e-12 * a) << turn << " " << phi;
      const bool symmetric = turn == 0.0 && phi == -0.5 * M_PI;  // either corner is farthest
      if (!symmetric) {
        EXPECT_NEAR(c3.arm_i[0], c2.arm_i[0], 1e-12 * a) << turn << " " << phi;
        EXPECT_NEAR(c3.arm_i[1], c2.arm_i[1], 1e-12 * a) << turn << " " << phi;
      }
      EXPECT_EQ(c3.arm_i[2], 0.0);
      EXPECT_EQ(c3.normal[2], 0.0);
      const Vec3 p = x + c3.arm_i;
      const double rho = std::hypot(p[0], p[1]);
      EXPECT_NEAR(c3.normal[0], -p[0] / rho, 1e-14);
      EXPECT_NEAR(c3.normal[1], -p[1] / rho, 1e-14);
      if (symmetric) {
        const double face_middle = rho_c + a - drum, sagitta = a * a / (2.0 * drum);
        EXPECT_GT(c3.overlap, face_middle + 0.25 * sagitta);
        EXPECT_LT(c3.overlap, face_middle + sagitta);
        RecordProperty("face_down_depth_over_sagitta", g3((c3.overlap - face_middle) / sagitta));
      }
    }
  // In the engine: rods of one length (c = 25 mm), the drum still, no gravity, turned by 0.3.
  DemSettings<3> s;
  s.time_step = 1e-6;
  s.threads = 1;
  s.shaped = true;
  s.grain = Superquadric::make(1.0, 1.0, 1.0, 2.0, 20.0);
  s.grain_half_length = c_half;
  DemSystem<3> sys(s);
  sys.add_material({5.84e6, 0.3, 2700});
  // Frictionless, elastic, no rolling resistance: the force is the normal one in any state.
  const ContactSettings cs = frictional_contacts(0.0, 0.0, 1.0);
  sys.set_pair_settings(0, 0, cs);
  sys.set_wall_settings(0, {5.84e6, 0.3, 2700}, cs);
  sys.set_walls(drum_walls<3>(drum, 0.0));
  sys.add_particle(v<3>(0.0, -(drum - 0.999 * a), 0.025), a, 0);
  sys.particles_mutable().q[0] = Orientation<3>{std::cos(0.15), 0.0, 0.0, std::sin(0.15)};
  sys.step();
  const Vec3 f = sys.particles().f[0];
  ASSERT_GT(norm(f), 0.0);
  EXPECT_EQ(f[2], 0.0);
  // Radial: along the normal at the contact point (off the centre's radius by its arm).
  const Superquadric g = sys.grain_shape(a);
  const auto& q = sys.particles().q[0];
  const GrainContact c = superquadric_cylinder_contact(
      PlacedGrain{&g, sys.particles().x[0], Quaternion{q[0], q[1], q[2], q[3]}}, drum);
  ASSERT_TRUE(c.touching);
  EXPECT_NEAR(cross(f / norm(f), c.normal)[2], 0.0, 1e-12);
  EXPECT_GT(dot(f, c.normal), 0.0);
}

// A short run of rods (d = 2 mm, L = 10 mm, n1 = 2, n2 = 20, one rod deep between two planes) set
// on a grid over the lower half of a drum of radius 30 mm turning at 2π rad/s (from the start),
// under gravity, for 0.1 s: no unresolved contact, the largest overlap below 5 % of the diameter,
// the kinetic energy below what the fall and the drum could have given (m g 2R + ½ m (Ω R)² per
// grain, in all), and the rods dragged counter-clockwise by the wall (their angular momentum about
// the axis positive: the grid is symmetric about x = 0, gravity gives none).
TEST(SuperquadricDrum, RodsInATurningDrumRunSanely) {
  const double drum = 0.03, r = 1e-3, length = 0.01, omega = 2.0 * M_PI;
  DemSettings<3> s;
  s.time_step = 1e-5;
  s.threads = 1;
  s.skin = 0.5e-3;
  s.gravity = v<3>(0.0, -9.81, 0.0);
  s.shaped = true;
  s.grain = Superquadric::make(1.0, 1.0, 1.0, 2.0, 20.0);
  s.grain_half_length = 0.5 * length;
  DemSystem<3> sys(s);
  const Material m{5.84e6, 0.3, 2700};
  sys.add_material(m);
  const ContactSettings cs = frictional_contacts(0.4, 0.05, 0.12);
  sys.set_pair_settings(0, 0, cs);
  sys.set_wall_settings(0, m, cs);
  WallSet<3> w = drum_walls<3>(drum, omega);
  for (auto [z, nz] : {std::pair{0.0, 1.0}, {length, -1.0}}) {
    PlaneWall<3> pl;
    pl.point = v<3>(0.0, 0.0, z);
    pl.normal = v<3>(0.0, 0.0, nz);
    w.add_plane(pl);
  }
  sys.set_walls(w);
  // A grid symmetric about x = 0 over the lower half, the sections' bounding circles apart.
  const double pitch = 2.0 * r * std::sqrt(2.0) * 1.05;
  for (double y = -drum + pitch; y < 0.0; y += pitch)
    for (int i = -20; i <= 20; ++i) {
      const double x = i * pitch;
      if (std::hypot(x, y) < drum - pitch) sys.add_particle(v<3>(x, y, 0.5 * length), r, 0);
    }
  const std::size_t n = sys.size();
  ASSERT_GT(n, 100u);
  double worst_overlap = 0.0, worst_energy = 0.0;
  double mass = 0.0;
  for (double mi : sys.particles().m) mass += mi;
  const double bound = mass * 9.81 * 2.0 * drum + 0.5 * mass * omega * omega * drum * drum;
  for (int k = 0; k < 10000; ++k) {
    sys.step();
    if (k % 200 == 199) {
      worst_overlap = std::max(worst_overlap, sys.contact_stats().max_overlap_ratio);
      worst_energy = std::max(worst_energy, sys.kinetic_energy() + sys.rotational_energy());
    }
  }
  const ShapeSolveStats st = sys.shape_solve_stats();
  EXPECT_EQ(st.unresolved, 0);
  EXPECT_LT(worst_overlap, 0.05);
  EXPECT_LT(worst_energy, bound);
  double lz = 0.0;
  const auto& p = sys.particles();
  for (std::size_t i = 0; i < n; ++i)
    lz += p.m[i] * (p.x[i][0] * p.v[i][1] - p.x[i][1] * p.v[i][0]);
  EXPECT_GT(lz, 0.0);
  EXPECT_EQ(sys.size(), n);
  RecordProperty("rods", std::to_string(n));
  RecordProperty("largest_overlap_ratio", g3(worst_overlap));
  RecordProperty("largest_energy_over_bound", g3(worst_energy / bound));
  RecordProperty("fallbacks", std::to_string(st.fallbacks));
  RecordProperty("solves", std::to_string(st.solves));
}

// The drum's packing of 3D rods of one length (the paper's rods at dem.diameter_scale = 3,
// 4.8 and 9 mm, L = 50 mm, in a slab one rod deep, a drum of radius 60 mm filled to 1/5): packed
// as the 2D problem of their sections in shelf rows and settled, trimmed and relaxed with the
// drum's contact; every rod inside the drum (its farthest point from the axis within the
// drum's radius plus 5 % of the small diameter), its axis still along z within 0.05 rad, the
// bed at rest, its solid fraction over the segment below the fill level between 0.4 and 0.8
// (the rods are 2/3 of their prisms), no unresolved contact.
TEST(SuperquadricDrum, RodsPackInTheDrum) {
  PackingRequest req;
  req.drum = true;
  req.radius = 0.06;
  req.fill_fraction = 0.2;
  req.thickness = 0.05;
  req.diameters = {0.0048, 0.009};
  req.mass_fractions = {0.6, 0.4};
  req.seed = 1;
  DemSettings<3> s;
  s.time_step = 2e-5;
  s.threads = 1;
  s.skin = 0.25 * req.diameters[0];
  s.gravity = v<3>(0.0, -9.81, 0.0);
  s.shaped = true;
  s.grain = Superquadric::make(1.0, 1.0, 1.0, 2.0, 20.0);
  s.grain_half_length = 0.025;
  DemSystem<3> sys(s);
  const Material al{5.84e6, 0.3, 2700};
  sys.add_material(al);
  const ContactSettings c = frictional_contacts(0.4, 0.05, 0.12);
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, al, c);
  WallSet<3> w = drum_walls<3>(req.radius, 2.0 * M_PI);
  for (auto [z, nz] : {std::pair{0.0, 1.0}, {req.thickness, -1.0}}) {
    PlaneWall<3> pl;
    pl.point = v<3>(0.0, 0.0, z);
    pl.normal = v<3>(0.0, 0.0, nz);
    w.add_plane(pl);
  }
  sys.set_walls(w);
  const PackingReport report = pack<3>(sys, req);
  const auto& p = sys.particles();
  ASSERT_GT(p.size(), 20u);
  double worst_tilt = 0.0, fastest = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Superquadric g = sys.grain_shape(p.r[i]);
    const Quaternion q{p.q[i][0], p.q[i][1], p.q[i][2], p.q[i][3]};
    const GrainContact cc = superquadric_cylinder_contact(PlacedGrain{&g, p.x[i], q}, 0.0);
    EXPECT_LE(cc.overlap, req.radius + 0.05 * req.diameters[0]) << i;
    const Vec3 axis = q.rotate(Vec3{{0.0, 0.0, 1.0}});
    worst_tilt = std::max(worst_tilt, std::acos(std::min(1.0, std::abs(axis[2]))));
    fastest = std::max(fastest, norm(p.v[i]));
  }
  EXPECT_LT(worst_tilt, 0.05);
  EXPECT_LT(fastest, 0.05);
  EXPECT_GT(report.packing_fraction, 0.4);
  EXPECT_LT(report.packing_fraction, 0.8);
  EXPECT_EQ(sys.shape_solve_stats().unresolved, 0);
  RecordProperty("rods", std::to_string(p.size()));
  RecordProperty("packing_fraction", g3(report.packing_fraction));
  RecordProperty("largest_tilt", g3(worst_tilt));
}

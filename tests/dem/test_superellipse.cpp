// Shaped grains in 2D (docs/dem.md "Shaped grains"): the superellipse section's area and
// moment against quadrature, its contact geometry against closed forms (circles, an ellipse on
// a plane) and against the independent support-function solve, the symmetry of a pair, the
// circle limit of the whole force against the disk kernel, and a rounded square and a disk on
// an incline.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem_test_util.hpp"
#include "granflow/dem/packing.hpp"
#include "granflow/dem/shape/superellipse.hpp"
#include "granflow/dem/shape/superellipse_contact.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

namespace {

/// ∫∫ 1 and ∫∫ (x² + y²) over |x/a|^n + |y/b|^n <= 1 by the midpoint rule on a fine grid.
void quadrature(const Superellipse& s, double& area, double& moment) {
  constexpr int kCells = 2000;
  const double hx = 2.0 * s.a / kCells, hy = 2.0 * s.b / kCells;
  area = moment = 0.0;
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j) {
      const double x = -s.a + (i + 0.5) * hx, y = -s.b + (j + 0.5) * hy;
      if (s.gauge(Vec2{{x, y}}) <= 1.0) {
        area += hx * hy;
        moment += (x * x + y * y) * hx * hy;
      }
    }
}

/// A 2D system of shaped grains (section scaled by each radius) or disks.
DemSystem<2> section_system(bool shaped, double n, double aspect, const ContactSettings& c,
                            double dt) {
  DemSettings<2> s;
  s.time_step = dt;
  s.threads = 1;
  s.skin = 1e-4;
  s.shaped = shaped;
  s.section = Superellipse::make(1.0, aspect, n);
  DemSystem<2> sys(s);
  sys.add_material({1e8, 0.3, 2500});
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, {kInf, 0.0, 0.0}, c);
  return sys;
}

/// The scaling at which the sections of i and j touch (the maximum over directions u of
/// u·(x_j − x_i) / (h_i(u) + h_j(−u))), by dense sampling: a first-touch reference.
double kmax_at_unit_distance(const PlacedSection& i, const PlacedSection& j) {
  const Turn2 &ri = i.turn, &rj = j.turn;
  double best = 0.0;
  for (int s = 0; s < 20000; ++s) {
    const double phi = 2.0 * M_PI * s / 20000;
    const Vec2 u{{std::cos(phi), std::sin(phi)}};
    Vec2 p;
    const double h = i.shape->support(ri.to_body(u), p) + j.shape->support(rj.to_body(-u), p);
    best = std::max(best, dot(u, j.centre - i.centre) / h);
  }
  return best;
}

}  // namespace

// Area and polar moment: closed forms (Beta functions) against quadrature to 1e-3 (the grid's
// resolution of the boundary), for an ellipse and two rounded rectangles; exact for a disk.
TEST(Superellipse, AreaAndMomentMatchQuadrature) {
  const Superellipse disk = Superellipse::make(0.7, 0.7, 2.0);
  EXPECT_NEAR(disk.area(), M_PI * 0.49, 1e-14);
  EXPECT_NEAR(disk.polar_moment(), 0.5 * M_PI * std::pow(0.7, 4), 1e-14);
  for (auto [a, b, n] : {std::tuple{1.0, 0.5, 2.0}, {1.0, 1.0, 20.0}, {0.8, 0.5, 4.0}}) {
    const Superellipse s = Superellipse::make(a, b, n);
    double area, moment;
    quadrature(s, area, moment);
    EXPECT_NEAR(s.area() / area, 1.0, 1e-3) << a << " " << b << " " << n;
    EXPECT_NEAR(s.polar_moment() / moment, 1.0, 1e-3) << a << " " << b << " " << n;
  }
  // Bounding radius: the square's corner a 2^{1/2 − 1/n}, and ≥ every boundary point.
  const Superellipse sq = Superellipse::make(1.0, 1.0, 20.0);
  EXPECT_NEAR(sq.rb, std::pow(2.0, 0.45), 1e-9);
  const Superellipse el = Superellipse::make(1.0, 0.6, 6.0);
  for (int k = 0; k < 1000; ++k) {
    const double t = 2.0 * M_PI * k / 1000;
    Vec2 p;
    el.support(Vec2{{std::cos(t), std::sin(t)}}, p);
    EXPECT_LE(norm(p), el.rb);
    EXPECT_NEAR(el.gauge(p), 1.0, 1e-12);  // support points lie on the boundary
  }
}

// Two circles: the overlap R_i + R_j − d, the normal along the centre line and the arms
// −R_i n, +R_j n, to 1e-12 of the radius, in one Newton step.
TEST(Superellipse, CirclesGiveTheSphereGeometry) {
  const Superellipse a = Superellipse::make(1.0e-3, 1.0e-3, 2.0);
  const Superellipse b = Superellipse::make(1.5e-3, 1.5e-3, 2.0);
  const Vec2 xi{{0.1, 0.2}}, xj{{0.1 + 2.49e-3 * std::cos(0.3), 0.2 + 2.49e-3 * std::sin(0.3)}};
  const SectionContact c =
      section_pair_contact(PlacedSection{&a, xi, 0.4}, PlacedSection{&b, xj, -1.1});
  ASSERT_TRUE(c.touching);
  EXPECT_FALSE(c.fallback);
  const Vec2 n = (xi - xj) / norm(xi - xj);
  EXPECT_NEAR(c.overlap, 2.5e-3 - norm(xi - xj), 1e-15);
  EXPECT_NEAR(c.normal[0], n[0], 1e-12);
  EXPECT_NEAR(c.normal[1], n[1], 1e-12);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(c.arm_i[k], -1.0e-3 * n[k], 1e-15);
    EXPECT_NEAR(c.arm_j[k], 1.5e-3 * n[k], 1e-15);
  }
}

// An ellipse on a plane: the overlap from the closed-form support function
// h(u) = √(a²u_x² + b²u_y²) of the turned ellipse, at many angles.
TEST(Superellipse, EllipseOnPlaneMatchesClosedForm) {
  const double a = 2e-3, b = 1e-3;
  const Superellipse e = Superellipse::make(a, b, 2.0);
  for (int k = 0; k < 50; ++k) {
    const double theta = 0.13 * k;
    const Vec2 x{{0.0, 1.9e-3 - 1e-5 * k}};
    const SectionContact c =
        section_plane_contact(PlacedSection{&e, x, theta}, Vec2{}, Vec2{{0.0, 1.0}});
    // Support in world direction −ŷ: body direction (−sin θ, −cos θ).
    const double h = std::hypot(a * std::sin(theta), b * std::cos(theta));
    const double expect = h - x[1];
    if (expect > 0.0) {
      ASSERT_TRUE(c.touching) << k;
      EXPECT_NEAR(c.overlap, expect, 1e-15) << k;
      EXPECT_NEAR(c.arm_i[1], -h, 1e-15) << k;  // the contact point is on the plane's side
    } else {
      EXPECT_FALSE(c.touching) << k;
    }
  }
}

// Ellipses and rounded squares (blockiness 2, 4, 20) in random placements at overlaps of
// 0.1–5 % of their distance: Newton's midway point agrees with the independent search (support
// functions and golden sections): overlaps to 1e-8 of the size (1e-6 of the smallest
// overlap), contact points to 1e-6 of the size, normals to 1e-6 (the golden sections' limits
// on these flat maxima); swapping the grains gives the same contact points and overlap and
// the opposite normal to 1e-11 of the size (Newton's tolerance).
TEST(Superellipse, NewtonAgreesWithSearchAndIsSymmetric) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int touching = 0, newton_iterations = 0;
  for (double n : {2.0, 4.0, 20.0}) {
    for (int k = 0; k < 200; ++k) {
      const double size = 1e-3;
      const Superellipse a = Superellipse::make(size, size * (0.5 + 0.5 * u(rng)), n);
      const Superellipse b = Superellipse::make(1.4 * size, 1.4 * size * (0.5 + 0.5 * u(rng)), n);
      const double phi = 2.0 * M_PI * u(rng);
      const Vec2 e{{std::cos(phi), std::sin(phi)}};
      PlacedSection i{&a, Vec2{{0.05, 0.02}}, 2.0 * M_PI * u(rng)};
      PlacedSection j{&b, i.centre + e, 2.0 * M_PI * u(rng)};
      // The scaling k at which the sections touch is proportional to the centre distance:
      // place j at an overlap of 0.1–5 % of the distance at first touch.
      j.centre = i.centre + e / kmax_at_unit_distance(i, j) * (1.0 - 0.001 - 0.049 * u(rng));
      const SectionContact c = section_pair_contact(i, j);
      const SectionContact s = section_pair_contact_by_search(i, j);
      const SectionContact r = section_pair_contact(j, i);
      ASSERT_EQ(c.touching, s.touching) << n << " " << k;
      ASSERT_EQ(c.touching, r.touching) << n << " " << k;
      if (!c.touching) continue;
      ++touching;
      newton_iterations += c.iterations;
      EXPECT_FALSE(c.fallback) << n << " " << k;
      EXPECT_FALSE(r.fallback) << n << " " << k;
      EXPECT_NEAR(c.overlap, s.overlap, 1e-8 * size) << n << " " << k;
      for (int q = 0; q < 2; ++q) {
        EXPECT_NEAR(c.normal[q], s.normal[q], 1e-6) << n << " " << k;
        EXPECT_NEAR(c.arm_i[q], s.arm_i[q], 1e-6 * size) << n << " " << k;
        EXPECT_NEAR(c.arm_j[q], s.arm_j[q], 1e-6 * size) << n << " " << k;
        // Symmetry: i's contact point seen from either side.
        EXPECT_NEAR(c.normal[q], -r.normal[q], 1e-12) << n << " " << k;
        EXPECT_NEAR(c.arm_i[q], r.arm_j[q], 1e-11 * size);
        EXPECT_NEAR(c.arm_j[q], r.arm_i[q], 1e-11 * size);
      }
      EXPECT_NEAR(c.overlap, r.overlap, 1e-11 * size);
    }
  }
  EXPECT_GT(touching, 200);
  RecordProperty("newton_iterations_per_contact",
                 std::to_string(static_cast<double>(newton_iterations) / touching));
}

// The circle limit of the whole contact: two disks and a disk on the floor, with sliding,
// spin and rolling resistance, as shaped grains of blockiness 2 and as disks: forces and torques
// to 1e-9 relative after each of 200 steps from the same state.
TEST(Superellipse, ASolveFromAnExactWarmStartIsASolveNotARejection) {
  // The statistics count every solve but the bounding-circle and box rejections; a pair whose
  // warm start already solves it takes no Newton iteration and is still a solve.
  const Superellipse a = Superellipse::make(1e-3, 1e-3, 20.0);
  PlacedSection i{&a, Vec2{{0.0, 0.0}}, 0.1};
  PlacedSection j{&a, Vec2{{1.9e-3, 0.3e-3}}, -0.2};
  WarmStart warm{};
  const SectionContact first = section_pair_contact(i, j, &warm);
  ASSERT_TRUE(first.touching);
  EXPECT_FALSE(first.rejected);
  EXPECT_GT(first.iterations, 0);
  const SectionContact again = section_pair_contact(i, j, &warm);  // the grains have not moved
  ASSERT_TRUE(again.touching);
  EXPECT_EQ(again.iterations, 0);
  EXPECT_FALSE(again.rejected);
  EXPECT_NEAR(again.overlap, first.overlap, 1e-12 * 1e-3);
  PlacedSection far{&a, Vec2{{5e-3, 0.0}}, 0.0};
  EXPECT_TRUE(section_pair_contact(i, far, &warm).rejected);  // beyond the bounding circles
  PlacedSection corner{&a, Vec2{{2.3e-3, 0.0}}, 0.0};         // within them, the boxes apart
  EXPECT_TRUE(section_pair_contact(PlacedSection{&a, Vec2{{0.0, 0.0}}, 0.0}, corner).rejected);
}

TEST(Superellipse, CircleLimitMatchesDiskKernel) {
  const ContactSettings c = frictional_contacts(0.4, 0.1, 0.5);
  auto disks = section_system(false, 2.0, 1.0, c, 2e-6);
  auto shaped = section_system(true, 2.0, 1.0, c, 2e-6);
  disks.set_walls(floor_walls<2>());
  shaped.set_walls(floor_walls<2>());
  for (auto* sys : {&disks, &shaped}) {
    sys->add_particle(v<2>(0.0, 0.00099), 1e-3, 0, v<2>(0.05, -0.02), 30.0);
    sys->add_particle(v<2>(0.00218, 0.0012), 1.2e-3, 0, v<2>(-0.1, 0.0), -50.0);
  }
  bool pair_touched = false;
  for (int k = 0; k < 200; ++k) {
    disks.step();
    shaped.step();
    const auto& p = disks.particles();
    const auto& q = shaped.particles();
    for (std::size_t i = 0; i < 2; ++i) {
      const double fs = norm(p.f[i]) + 1e-30, ts = std::abs(p.t[i]) + 1e-30;
      EXPECT_LE(norm(p.f[i] - q.f[i]), 1e-9 * fs) << "step " << k << " particle " << i;
      EXPECT_LE(std::abs(p.t[i] - q.t[i]), 1e-9 * (ts + fs * 1e-3))
          << "step " << k << " particle " << i;
    }
    pair_touched = pair_touched || norm(p.f[1]) > 0.0;  // particle 1 touches no wall
  }
  EXPECT_TRUE(pair_touched);
  EXPECT_EQ(shaped.shape_solve_stats().fallbacks, 0);
}

// On an incline (gravity tilted by θ, floor y = 0, μ_s = 0.4, no rolling resistance): a rounded
// square (blockiness 20) sticks at tan θ = 0.3 and slides without turning at tan θ = 0.6 with
// a = g (sin θ − μ cos θ) within 2 %; a disk rolls at both (a = (2/3) g sin θ within 2 %).
TEST(Superellipse, RoundedSquareSlidesWhereADiskRolls) {
  const double mu = 0.4, g = 9.81, r = 2e-3;
  for (double tan_theta : {0.3, 0.6}) {
    const double theta = std::atan(tan_theta);
    for (bool square : {true, false}) {
      auto sys =
          section_system(square, square ? 20.0 : 2.0, 1.0, frictional_contacts(mu, 0.0, 0.5), 1e-6);
      sys.set_walls(floor_walls<2>());
      sys.settings().gravity = v<2>(g * std::sin(theta), -g * std::cos(theta));
      sys.add_particle(v<2>(0.0, r * 0.9999), r, 0);
      for (int k = 0; k < 20000; ++k) sys.step();  // settle onto the plane
      const double v0 = sys.particles().v[0][0], t0 = sys.time();
      for (int k = 0; k < 50000; ++k) sys.step();
      const auto& p = sys.particles();
      const double accel = (p.v[0][0] - v0) / (sys.time() - t0);
      if (square) {
        EXPECT_NEAR(p.q[0], 0.0, 1e-3) << tan_theta;  // no tipping
        if (tan_theta < mu)
          EXPECT_NEAR(p.v[0][0], 0.0, 1e-3) << tan_theta;
        else
          EXPECT_NEAR(accel / (g * (std::sin(theta) - mu * std::cos(theta))), 1.0, 0.02);
      } else {
        EXPECT_NEAR(accel / (2.0 / 3.0 * g * std::sin(theta)), 1.0, 0.02) << tan_theta;
      }
    }
  }
}

// The paper's packing steps with rounded squares of blockiness 20 (the paper's rod read
// literally): inserted by their bounding circles, settled, trimmed and relaxed in a small column,
// every contact solved (no unresolved contact; fallbacks counted), at rest (rms speed below
// 0.02 m/s), inside the box, its highest centre within one large grain's diagonal of the height,
// overlaps below 15 % of the diameter.
TEST(Superellipse, RoundedSquaresPackWithEveryContactResolved) {
  ContactSettings c = frictional_contacts(0.4, 0.05, 0.12);
  DemSettings<2> s;
  s.time_step = 3.75e-5;
  s.gravity = v<2>(0, -9.81);
  s.skin = 0.25 * 0.0048;
  s.threads = 1;
  s.shaped = true;
  s.section = Superellipse::make(1.0, 1.0, 20.0);
  DemSystem<2> sys(s);
  const Material al{5.84e6, 0.3, 2700};
  sys.add_material(al);
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, al, c);
  WallSet<2> w;
  for (auto [p, n] : {std::pair{v<2>(0, 0), v<2>(0, 1)},
                      {v<2>(0, 0), v<2>(1, 0)},
                      {v<2>(0.08, 0), v<2>(-1, 0)}}) {
    PlaneWall<2> pl;
    pl.point = p;
    pl.normal = n;
    w.add_plane(pl);
  }
  sys.set_walls(w);
  PackingRequest req;
  req.width = 0.08;
  req.height = 0.07;
  req.diameters = {0.0048, 0.009};
  req.mass_fractions = {0.6, 0.4};
  pack<2>(sys, req);
  const auto& p = sys.particles();
  EXPECT_GT(p.size(), 40u);
  double top = 0.0, vmax = 0.0, k = 0.0, m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.x[i][0], 0.0);
    EXPECT_LE(p.x[i][0], req.width);
    top = std::max(top, p.x[i][1]);
    vmax = std::max(vmax, norm(p.v[i]));
    k += p.m[i] * norm2(p.v[i]);
    m += p.m[i];
  }
  EXPECT_NEAR(top, req.height, 0.009 * std::sqrt(2.0));  // the highest centre
  EXPECT_LT(std::sqrt(k / m), 0.02);  // rms speed: at rest (a few rattlers move faster)
  EXPECT_LT(vmax, 0.15);
  EXPECT_LT(sys.contact_stats().max_overlap_ratio, 0.15);
  const ShapeSolveStats st = sys.shape_solve_stats();
  EXPECT_EQ(st.unresolved, 0);
  EXPECT_GT(st.solves, 0);
  RecordProperty("fallbacks", std::to_string(st.fallbacks));
  RecordProperty("newton_iterations_per_solve",
                 std::to_string(static_cast<double>(st.iterations) / st.solves));
}

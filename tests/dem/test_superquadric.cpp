// Shaped grains in 3D (docs/dem.md "Shaped grains"): the superquadric's gauge against finite
// differences, its support function against the surface, its volume and inertia against
// quadrature and the closed forms of the sphere and ellipsoid; its contact geometry against
// closed forms (spheres, an ellipsoid on a plane) and against the independent support-function
// search, the symmetry of a pair, and the warm start.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "granflow/dem/shape/quaternion.hpp"
#include "granflow/dem/shape/superquadric.hpp"
#include "granflow/dem/shape/superquadric_contact.hpp"
#include "shape_test_util.hpp"

using namespace granflow;
using namespace granflow::dem;
using granflow::dem::test::random_rotation;
using granflow::dem::test::scientific;

namespace {

/// The shapes the tests sweep: sphere, ellipsoid, the paper's rod read literally (n1 = 2,
/// n2 = 20, a = b = d/2, c = L/2), the circular rod (n2 = 2, n1 = 20), and two general ones.
std::vector<Superquadric> test_shapes() {
  return {
      Superquadric::make(1.0, 1.0, 1.0, 2.0, 2.0),  Superquadric::make(1.0, 0.6, 1.7, 2.0, 2.0),
      Superquadric::make(0.5, 0.5, 4.0, 2.0, 20.0), Superquadric::make(0.5, 0.5, 4.0, 20.0, 2.0),
      Superquadric::make(1.0, 0.7, 0.4, 4.0, 8.0),  Superquadric::make(0.8, 1.1, 0.9, 3.5, 2.7),
      Superquadric::make(1.0, 1.0, 1.0, 40.0, 40.0)};
}

Vec3 unit_random(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Vec3 v{{n(rng), n(rng), n(rng)}};
  return v / norm(v);
}

/// ∫1, ∫x², ∫y², ∫z² over the grain by the midpoint rule over a quadrant of the x–y plane, with
/// the exact height z_max(x, y) = c (1 − R^n1)^(1/n1) of the surface above each point.
std::array<double, 4> quadrature(const Superquadric& s, int cells) {
  const double hx = s.a / cells, hy = s.b / cells;
  std::array<double, 4> m{};
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      const double x = (i + 0.5) * hx, y = (j + 0.5) * hy;
      const double R = std::pow(std::pow(x / s.a, s.n2) + std::pow(y / s.b, s.n2), 1.0 / s.n2);
      if (R >= 1.0) continue;
      const double z = s.c * std::pow(1.0 - std::pow(R, s.n1), 1.0 / s.n1);
      const double w = 4.0 * hx * hy;  // four quadrants
      m[0] += w * 2.0 * z;
      m[1] += w * 2.0 * z * x * x;
      m[2] += w * 2.0 * z * y * y;
      m[3] += w * 2.0 * z * z * z / 3.0;
    }
  return m;
}

}  // namespace

// G, ∇G and the Hessian: degree-one homogeneity (G(kp) = k G(p), ∇G·p = G, H p = 0) to 1e-12,
// and ∇G and H against central differences of G and ∇G to 1e-6 relative, at points near the
// centre, near the surface, far away (10^6 sizes) and near the axes, for exponents up to 40.
TEST(Superquadric, GaugeDerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const Superquadric& s : test_shapes()) {
    for (int k = 0; k < 200; ++k) {
      Vec3 dir = unit_random(rng);
      if (k % 4 == 1) dir = Vec3{{1e-7 * dir[0], 1e-7 * dir[1], dir[2]}};  // near the z axis
      if (k % 4 == 2) dir = Vec3{{dir[0], dir[1], 1e-7 * dir[2]}};         // near z = 0
      const double scale = std::pow(10.0, -3.0 + 9.0 * u(rng));            // 1e-3 .. 1e6
      const Vec3 p = scale * dir / s.gauge(dir);
      double G;
      Vec3 g;
      Sym3 H;
      s.gauge(p, G, g, H);
      ASSERT_TRUE(std::isfinite(G)) << k;
      EXPECT_NEAR(G / scale, 1.0, 1e-12);
      EXPECT_NEAR(s.gauge(2.5 * p) / (2.5 * G), 1.0, 1e-12);
      EXPECT_NEAR(dot(g, p) / G, 1.0, 1e-12);
      Vec3 g2;
      EXPECT_EQ(s.gauge(p, g2), G);
      for (int r = 0; r < 3; ++r) {
        EXPECT_EQ(g2[r], g[r]);
        double hp = 0.0;
        for (int c = 0; c < 3; ++c) hp += H(r, c) * p[c];
        // The terms of H p are of the size (n − 1) |∇G|.
        EXPECT_LE(std::abs(hp), 1e-12 * std::max(s.n1, s.n2) * norm(g)) << k;
      }
      if (k % 4 != 0) continue;  // central differences where the point is well inside a patch
      const double gscale = norm(g);
      double hscale = 0.0;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) hscale = std::max(hscale, std::abs(H(r, c)));
      for (int c = 0; c < 3; ++c) {
        // Fourth-order differences, the step small against the coordinate itself (the powers
        // t^(n−2) of a small ratio t vary on the scale of t).
        const double e = 1e-4 * std::max(std::abs(p[c]), 1e-4 * scale);
        auto at = [&](double t, Vec3& gt) {
          Vec3 q = p;
          q[c] += t;
          return s.gauge(q, gt);
        };
        Vec3 g1, g2, g3, g4;
        const double G1 = at(-2.0 * e, g1), G2 = at(-e, g2), G3 = at(e, g3), G4 = at(2.0 * e, g4);
        EXPECT_NEAR((G1 - 8.0 * G2 + 8.0 * G3 - G4) / (12.0 * e), g[c], 1e-6 * gscale) << k;
        for (int r = 0; r < 3; ++r)
          EXPECT_NEAR((g1[r] - 8.0 * g2[r] + 8.0 * g3[r] - g4[r]) / (12.0 * e), H(r, c),
                      1e-5 * hscale + 1e-8 * gscale / scale)
              << k << " " << r << c << " n " << s.n1 << " " << s.n2;
      }
    }
  }
}

// The support function h(u) = max over the grain of u·p in closed form (the nested dual norm):
// its point lies on the surface (G = 1 to 1e-12), attains u·p = h, has the outward normal u
// (∇G ∥ u to 1e-9: for a convex body, this makes it the maximum), and no surface point of a
// dense sampling exceeds h. The bounding radius (padded by 1e-6) bounds every support point and
// sampled surface point and is reached by one of them to 1e-3; it is exact for the sphere.
TEST(Superquadric, SupportFunctionIsTheMaximum) {
  std::mt19937_64 rng(5);
  for (const Superquadric& s : test_shapes()) {
    // Surface points, radially projected from a dense set of directions.
    std::vector<Vec3> surface;
    for (int k = 0; k < 20000; ++k) {
      const Vec3 d = unit_random(rng);
      surface.push_back(d / s.gauge(d));
    }
    double farthest = 0.0;
    for (int k = 0; k < 300; ++k) {
      const Vec3 u = unit_random(rng);
      Vec3 p;
      const double h = s.support(u, p);
      EXPECT_NEAR(s.gauge(p), 1.0, 1e-12) << k;
      EXPECT_NEAR(dot(u, p), h, 1e-12 * h) << k;
      Vec3 g;
      s.gauge(p, g);
      const Vec3 gn = g / norm(g);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(gn[c], u[c], 1e-9) << k;
      double best = 0.0;
      for (const Vec3& q : surface) best = std::max(best, dot(u, q));
      EXPECT_LE(best, h * (1.0 + 1e-12)) << k;
      EXPECT_LE(norm(p), s.rb) << k;
      EXPECT_LE(h, s.rb);
      farthest = std::max(farthest, norm(p));
    }
    for (const Vec3& q : surface) farthest = std::max(farthest, norm(q));
    EXPECT_GE(farthest, s.rb * (1.0 - 1e-3));
    EXPECT_LE(farthest, s.rb);
  }
  // Closed forms: the ellipsoid's h(u) = √Σ (a_k u_k)², the sphere's and cube-like corner radius.
  const Superquadric e = Superquadric::make(1.0, 0.6, 1.7, 2.0, 2.0);
  for (int k = 0; k < 100; ++k) {
    const Vec3 u = unit_random(rng);
    Vec3 p;
    EXPECT_NEAR(e.support(u, p), std::hypot(e.a * u[0], e.b * u[1], e.c * u[2]), 1e-15);
  }
  EXPECT_NEAR(e.rb, 1.7, 1.7e-6);
  EXPECT_NEAR(Superquadric::make(0.7, 0.7, 0.7, 2.0, 2.0).rb, 0.7, 1e-11);
  // a = b = c, n1 = n2 = n: the corner (1, 1, 1) 3^{−1/n}, at √3 · 3^{−1/n}.
  EXPECT_NEAR(Superquadric::make(1.0, 1.0, 1.0, 40.0, 40.0).rb,
              std::sqrt(3.0) * std::pow(3.0, -1.0 / 40), 2e-6);
}

// Volume and principal inertia from the Beta-function closed forms: exact for a sphere
// (4/3 π r³, 2/5 m r²) and an ellipsoid (4/3 π abc, m (b² + c²)/5, ...) to 1e-14, and against
// quadrature (2D midpoint rule with the exact height) to 1e-3 for the other shapes.
TEST(Superquadric, VolumeAndInertiaMatchQuadrature) {
  const double rho = 2700.0;
  const Superquadric ball = Superquadric::make(0.7, 0.7, 0.7, 2.0, 2.0);
  const double vb = 4.0 / 3.0 * M_PI * std::pow(0.7, 3);
  EXPECT_NEAR(ball.volume() / vb, 1.0, 1e-14);
  EXPECT_NEAR(ball.equivalent_radius(), 0.7, 1e-14);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(ball.principal_inertia(rho)[k] / (0.4 * rho * vb * 0.49), 1.0, 1e-14);
  const Superquadric el = Superquadric::make(1.0, 0.6, 1.7, 2.0, 2.0);
  const double ve = 4.0 / 3.0 * M_PI * 1.0 * 0.6 * 1.7, me = rho * ve;
  EXPECT_NEAR(el.volume() / ve, 1.0, 1e-14);
  const Vec3 ie = el.principal_inertia(rho);
  EXPECT_NEAR(ie[0] / (me * (0.36 + 2.89) / 5.0), 1.0, 1e-14);
  EXPECT_NEAR(ie[1] / (me * (1.0 + 2.89) / 5.0), 1.0, 1e-14);
  EXPECT_NEAR(ie[2] / (me * (1.0 + 0.36) / 5.0), 1.0, 1e-14);
  double worst = 0.0;
  for (const Superquadric& s : test_shapes()) {
    const auto q = quadrature(s, 1000);
    const Vec3 m = s.second_moments();
    EXPECT_NEAR(s.volume() / q[0], 1.0, 1e-3) << s.n1 << " " << s.n2;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m[k] / q[k + 1], 1.0, 1e-3) << s.n1 << " " << s.n2;
    worst = std::max(worst, std::abs(s.volume() / q[0] - 1.0));
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(m[k] / q[k + 1] - 1.0));
  }
  RecordProperty("worst_relative_difference", std::to_string(worst));
}

// Two spheres (n1 = n2 = 2, a = b = c) in any orientation: the overlap R_i + R_j − d, the normal
// along the centre line and the arms −R_i n, +R_j n, to 1e-12 of the radii, converged at the
// start (the centre-line point is exact); a sphere on a plane likewise.
TEST(Superquadric, SpheresGiveTheSphereGeometry) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double ra = 1.0e-3, rb = 1.5e-3;
  const Superquadric a = Superquadric::make(ra, ra, ra, 2.0, 2.0);
  const Superquadric b = Superquadric::make(rb, rb, rb, 2.0, 2.0);
  for (int k = 0; k < 50; ++k) {
    const Vec3 e = unit_random(rng);
    const Vec3 xi{{0.1, 0.2, -0.3}};
    const Vec3 xj = xi + (ra + rb) * (1.0 - 0.001 - 0.049 * u(rng)) * e;
    const PlacedGrain i{&a, xi, random_rotation(rng)}, j{&b, xj, random_rotation(rng)};
    const GrainContact c = superquadric_pair_contact(i, j);
    ASSERT_TRUE(c.touching) << k;
    EXPECT_FALSE(c.fallback);
    EXPECT_EQ(c.iterations, 0);
    const Vec3 n = (xi - xj) / norm(xi - xj);
    EXPECT_NEAR(c.overlap, ra + rb - norm(xi - xj), 1e-12 * (ra + rb)) << k;
    for (int q = 0; q < 3; ++q) {
      EXPECT_NEAR(c.normal[q], n[q], 1e-12) << k;
      EXPECT_NEAR(c.arm_i[q], -ra * n[q], 1e-12 * ra) << k;
      EXPECT_NEAR(c.arm_j[q], rb * n[q], 1e-12 * rb) << k;
    }
    // On a plane through the origin with normal −e: the overlap R − distance, the arm −R n.
    const Vec3 pn = -e;
    const PlacedGrain s{&a, 0.9 * ra * e * -1.0, random_rotation(rng)};
    const GrainContact w = superquadric_plane_contact(s, Vec3{}, pn);
    ASSERT_TRUE(w.touching);
    EXPECT_NEAR(w.overlap, 0.1 * ra, 1e-12 * ra);
    for (int q = 0; q < 3; ++q) EXPECT_NEAR(w.arm_i[q], -ra * pn[q], 1e-12 * ra);
  }
  // Apart: no contact.
  const PlacedGrain i{&a, Vec3{}, Quaternion{}}, j{&b, Vec3{{0.0, 0.0, 2.6e-3}}, Quaternion{}};
  EXPECT_FALSE(superquadric_pair_contact(i, j).touching);
  EXPECT_FALSE(
      superquadric_plane_contact(i, Vec3{{0.0, 0.0, -1.1e-3}}, Vec3{{0.0, 0.0, 1.0}}).touching);
}

// An ellipsoid on a plane, in random orientations and heights: the overlap from the closed-form
// support function h(u) = √Σ (a_k u_k)² (u the plane's inward normal in the body frame) to 1e-12
// of h, and the contact point at depth h below the centre.
TEST(Superquadric, EllipsoidOnPlaneMatchesClosedForm) {
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Superquadric e = Superquadric::make(2e-3, 1e-3, 3e-3, 2.0, 2.0);
  const Vec3 point{{0.0, 0.0, 0.01}}, n = unit_random(rng);
  int touching = 0;
  for (int k = 0; k < 200; ++k) {
    const Quaternion q = random_rotation(rng);
    const Vec3 ub = q.rotate_inverse(-n);
    const double h = std::hypot(e.a * ub[0], e.b * ub[1], e.c * ub[2]);
    const double height = 3e-3 * u(rng);
    const GrainContact c =
        superquadric_plane_contact(PlacedGrain{&e, point + height * n, q}, point, n);
    if (h - height > 0.0) {
      ++touching;
      ASSERT_TRUE(c.touching) << k;
      EXPECT_NEAR(c.overlap, h - height, 1e-12 * h) << k;
      EXPECT_NEAR(dot(c.arm_i, n), -h, 1e-12 * h) << k;
      EXPECT_NEAR(e.gauge(q.rotate_inverse(c.arm_i)), 1.0, 1e-12);
    } else {
      EXPECT_FALSE(c.touching) << k;
    }
  }
  EXPECT_GT(touching, 100);
}

namespace {

/// A random pair of the family `f` (0: ellipsoids, 1: the paper's rods n1 = 2, n2 = 20, d = 3 mm,
/// L = 50 mm, 2: the circular rods n2 = 2, n1 = 20, same size) placed at an overlap of 0.1–5 % of
/// the centre distance at first touch.
struct RandomPair {
  Superquadric a, b;
  PlacedGrain i{nullptr, {}, {}}, j{nullptr, {}, {}};
};

void place_pair(int f, std::mt19937_64& rng, RandomPair& p) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (f == 0) {
    p.a = Superquadric::make(1e-3, 1e-3 * (0.4 + 0.6 * u(rng)), 1e-3 * (0.4 + 1.6 * u(rng)), 2.0,
                             2.0);
    p.b = Superquadric::make(1.4e-3, 1.4e-3 * (0.4 + 0.6 * u(rng)), 1.4e-3 * (0.4 + 1.6 * u(rng)),
                             2.0, 2.0);
  } else {
    const double n1 = f == 1 ? 2.0 : 20.0, n2 = f == 1 ? 20.0 : 2.0;
    p.a = Superquadric::make(1.5e-3, 1.5e-3, 25e-3, n1, n2);
    p.b = p.a;
  }
  p.i = PlacedGrain{&p.a, Vec3{{0.05, 0.02, 0.01}}, random_rotation(rng)};
  p.j = PlacedGrain{&p.b, p.i.centre + unit_random(rng), random_rotation(rng)};
  // k is proportional to the centre distance: place j at 0.1–5 % inside first touch.
  const double k1 = superquadric_touching_scale(p.i, p.j);
  p.j.centre = p.i.centre + (p.j.centre - p.i.centre) * ((1.0 - 0.001 - 0.049 * u(rng)) / k1);
}

}  // namespace

// Ellipsoids, the paper's rods and circular rods in random placements and orientations at
// 0.1–5 % overlap: Newton's midway point agrees with the independent search (support functions
// and nested golden sections) — k to 1e-10, overlaps to 1e-7 of the smallest half-axis, normals
// to 1e-6, contact points to 1e-6 of the smallest half-axis (the golden sections' limits on
// flat optima) — and swapping the grains gives the same contact points and overlap (to 1e-11 of
// the half-axis) and the opposite normal (to 1e-11): Newton's tolerance.
TEST(Superquadric, NewtonAgreesWithSearchAndIsSymmetric) {
  std::mt19937_64 rng(23);
  for (int f = 0; f < 3; ++f) {
    int touching = 0, iterations = 0;
    double worst_k = 0.0, worst_overlap = 0.0, worst_normal = 0.0, worst_arm = 0.0;
    double worst_swap = 0.0;
    for (int k = 0; k < 80; ++k) {
      RandomPair p;
      place_pair(f, rng, p);
      const double size = std::min({p.a.a, p.a.b, p.a.c, p.b.a, p.b.b, p.b.c});
      const GrainContact c = superquadric_pair_contact(p.i, p.j);
      const GrainContact s = superquadric_pair_contact_by_search(p.i, p.j);
      const GrainContact r = superquadric_pair_contact(p.j, p.i);
      ASSERT_TRUE(s.touching) << f << " " << k;
      ASSERT_TRUE(c.touching) << f << " " << k;
      ASSERT_TRUE(r.touching) << f << " " << k;
      ++touching;
      iterations += c.iterations;
      EXPECT_FALSE(c.fallback) << f << " " << k;
      EXPECT_FALSE(r.fallback) << f << " " << k;
      EXPECT_NEAR(c.scale_k, s.scale_k, 1e-10) << f << " " << k;
      EXPECT_NEAR(c.overlap, s.overlap, 1e-7 * size) << f << " " << k;
      EXPECT_NEAR(c.overlap, r.overlap, 1e-11 * size) << f << " " << k;
      worst_k = std::max(worst_k, std::abs(c.scale_k - s.scale_k));
      worst_overlap = std::max(worst_overlap, std::abs(c.overlap - s.overlap) / size);
      worst_normal = std::max(worst_normal, norm(c.normal - s.normal));
      worst_arm =
          std::max(worst_arm, std::max(norm(c.arm_i - s.arm_i), norm(c.arm_j - s.arm_j)) / size);
      worst_swap = std::max({worst_swap, norm(c.normal + r.normal), norm(c.arm_i - r.arm_j) / size,
                             norm(c.arm_j - r.arm_i) / size});
      for (int q = 0; q < 3; ++q) {
        EXPECT_NEAR(c.normal[q], s.normal[q], 1e-6) << f << " " << k;
        EXPECT_NEAR(c.arm_i[q], s.arm_i[q], 1e-6 * size) << f << " " << k;
        EXPECT_NEAR(c.arm_j[q], s.arm_j[q], 1e-6 * size) << f << " " << k;
        EXPECT_NEAR(c.normal[q], -r.normal[q], 1e-11) << f << " " << k;
        EXPECT_NEAR(c.arm_i[q], r.arm_j[q], 1e-11 * size) << f << " " << k;
        EXPECT_NEAR(c.arm_j[q], r.arm_i[q], 1e-11 * size) << f << " " << k;
      }
    }
    const std::string family = "_family_" + std::to_string(f);
    RecordProperty("worst_k" + family, scientific(worst_k));
    RecordProperty("worst_overlap" + family, scientific(worst_overlap));
    RecordProperty("worst_normal" + family, scientific(worst_normal));
    RecordProperty("worst_arm" + family, scientific(worst_arm));
    RecordProperty("worst_swap" + family, scientific(worst_swap));
    RecordProperty("newton_iterations_per_contact_family_" + std::to_string(f),
                   std::to_string(static_cast<double>(iterations) / touching));
  }
}

// The warm start: after a step's worth of motion (j moved by 1e-3 of the smaller half-axis
// and both turned by 1e-3 rad), Newton started from the last solve needs fewer iterations in
// total than from the centre line, for the same contact (overlap to 1e-11 of the half-axis).
TEST(Superquadric, WarmStartReducesIterations) {
  std::mt19937_64 rng(29);
  for (int f = 0; f < 3; ++f) {
    int cold = 0, warm_total = 0;
    for (int k = 0; k < 40; ++k) {
      RandomPair p;
      place_pair(f, rng, p);
      const double size = std::min({p.a.a, p.a.b, p.a.c, p.b.a, p.b.b, p.b.c});
      WarmStart warm{};
      ASSERT_TRUE(superquadric_pair_contact(p.i, p.j, &warm).touching);
      p.j.centre += 1e-3 * size * unit_random(rng);
      p.i.orientation = (p.i.orientation * Quaternion::from_axis_angle(unit_random(rng), 1e-3));
      p.j.orientation = (p.j.orientation * Quaternion::from_axis_angle(unit_random(rng), 1e-3));
      const GrainContact c = superquadric_pair_contact(p.i, p.j);
      const GrainContact w = superquadric_pair_contact(p.i, p.j, &warm);
      ASSERT_EQ(c.touching, w.touching);
      EXPECT_FALSE(w.fallback);
      if (c.touching) {
        EXPECT_NEAR(c.overlap, w.overlap, 1e-11 * size);
      }
      cold += c.iterations;
      warm_total += w.iterations;
    }
    EXPECT_LT(warm_total, cold) << f;
    RecordProperty("iterations_cold_family_" + std::to_string(f), std::to_string(cold / 40.0));
    RecordProperty("iterations_warm_family_" + std::to_string(f),
                   std::to_string(warm_total / 40.0));
  }
}

// Blockiness 40 in all directions (near cubes, the exponent limit the gauge is written for) in
// random placements at 0.1–5 % overlap: every contact is resolved and touching; where Newton
// falls back (several of these 40), the result is the search's.
TEST(Superquadric, HighBlockinessIsResolvedWithFallback) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Superquadric a = Superquadric::make(1.5e-3, 1.5e-3, 3e-3, 40.0, 40.0);
  int fallbacks = 0;
  for (int k = 0; k < 40; ++k) {
    PlacedGrain i{&a, Vec3{}, random_rotation(rng)}, j{&a, unit_random(rng), random_rotation(rng)};
    j.centre = j.centre * ((1.0 - 0.001 - 0.049 * u(rng)) / superquadric_touching_scale(i, j));
    const GrainContact c = superquadric_pair_contact(i, j);
    ASSERT_TRUE(c.resolved) << k;
    ASSERT_TRUE(c.touching) << k;
    if (!c.fallback) continue;
    ++fallbacks;
    const GrainContact s = superquadric_pair_contact_by_search(i, j);
    EXPECT_EQ(c.overlap, s.overlap);
    for (int q = 0; q < 3; ++q) EXPECT_EQ(c.normal[q], s.normal[q]);
  }
  RecordProperty("fallbacks_of_40", std::to_string(fallbacks));
}

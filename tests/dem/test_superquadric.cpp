// Shaped grains in 3D (docs/dem.md "Shaped grains"): the superquadric's gauge against finite
// differences, its support function against the surface, its volume and inertia against
// quadrature and the closed forms of the sphere and ellipsoid.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

#include "granflow/dem/shape/superquadric.hpp"

using namespace granflow;
using namespace granflow::dem;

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

// The mean-curvature contact radius (dem.superquadric.contact_radius = "mean_curvature",
// docs/dem.md "The contact radius"): the curvature of the circle and the sphere, of an ellipse and
// an ellipsoid against their closed forms, the clamp, and the engine's sphere limit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem_test_util.hpp"
#include "granflow/dem/shape/mean_curvature.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

// The circle and the sphere of radius r: κ = 1/r at 200 random points of each, to 1e-13
// relative; and on the level set through a point off the surface, times G, the same.
TEST(MeanCurvature, CircleAndSphereGiveTheirRadius) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0.0, 1.0);
  const double r = 1.7e-3;
  const Superellipse circle = Superellipse::make(r, r, 2.0);
  const Superquadric sphere = Superquadric::make(r, r, r, 2.0, 2.0);
  for (int k = 0; k < 200; ++k) {
    Vec2 e2{{n(rng), n(rng)}};
    e2 = e2 / norm(e2);
    Vec3 e3{{n(rng), n(rng), n(rng)}};
    e3 = e3 / norm(e3);
    const double off = 1.0 + 0.1 * (k % 3 - 1);  // on, inside and outside the surface
    EXPECT_NEAR(mean_curvature(circle, off * r * e2) * r, 1.0, 1e-13);
    EXPECT_NEAR(mean_curvature(sphere, off * r * e3) * r, 1.0, 1e-13);
    EXPECT_NEAR(curvature_radius(mean_curvature(sphere, r * e3), r) / r, 1.0, 1e-13);
  }
}

// The ellipse x²/a² + y²/b² = 1 (a = 1, b = 0.4): κ = a/b² at (a, 0), b/a² at (0, b), and
// κ(t) = a b / (a² sin² t + b² cos² t)^(3/2) at (a cos t, b sin t), to 1e-12 relative.
// The ellipsoid (a, b, c) = (1, 0.6, 2.5): mean curvature (a/b² + a/c²)/2 at (a, 0, 0),
// (b/a² + b/c²)/2 at (0, b, 0) and (c/a² + c/b²)/2 at (0, 0, c), to 1e-12 relative.
TEST(MeanCurvature, EllipseAndEllipsoidMatchClosedForms) {
  const double a = 1.0, b = 0.4;
  const Superellipse e = Superellipse::make(a, b, 2.0);
  EXPECT_NEAR(mean_curvature(e, Vec2{{a, 0.0}}) / (a / (b * b)), 1.0, 1e-12);
  EXPECT_NEAR(mean_curvature(e, Vec2{{0.0, -b}}) / (b / (a * a)), 1.0, 1e-12);
  for (double t = 0.05; t < 2.0 * M_PI; t += 0.1) {
    const double s = std::sin(t), c = std::cos(t);
    const double exact = a * b / std::pow(a * a * s * s + b * b * c * c, 1.5);
    EXPECT_NEAR(mean_curvature(e, Vec2{{a * c, b * s}}) / exact, 1.0, 1e-12) << t;
  }
  const double ea = 1.0, eb = 0.6, ec = 2.5;
  const Superquadric el = Superquadric::make(ea, eb, ec, 2.0, 2.0);
  auto mean = [](double x, double y, double z) { return 0.5 * (x / (y * y) + x / (z * z)); };
  EXPECT_NEAR(mean_curvature(el, Vec3{{ea, 0.0, 0.0}}) / mean(ea, eb, ec), 1.0, 1e-12);
  EXPECT_NEAR(mean_curvature(el, Vec3{{0.0, -eb, 0.0}}) / mean(eb, ea, ec), 1.0, 1e-12);
  EXPECT_NEAR(mean_curvature(el, Vec3{{0.0, 0.0, ec}}) / mean(ec, ea, eb), 1.0, 1e-12);
}

// The clamp: the middle of a face of blockiness 20 is flat (κ = 0 there, in 2D and along the
// section in 3D), its radius 10 r_eq; a curvature sharper than 10/r_eq gives r_eq/10; a
// non-finite one, 10 r_eq; inside the range, 1/κ itself.
TEST(MeanCurvature, RadiusIsClampedToTenTimesEitherWay) {
  const Superellipse square = Superellipse::make(1.0, 1.0, 20.0);
  const double r_eq = square.equivalent_radius();
  EXPECT_EQ(mean_curvature(square, Vec2{{1.0, 0.0}}), 0.0);
  EXPECT_EQ(curvature_radius(mean_curvature(square, Vec2{{1.0, 0.0}}), r_eq), 10.0 * r_eq);
  EXPECT_EQ(curvature_radius(1e6, r_eq), 0.1 * r_eq);
  EXPECT_EQ(curvature_radius(std::nan(""), r_eq), 10.0 * r_eq);
  EXPECT_EQ(curvature_radius(-1.0, r_eq), 10.0 * r_eq);
  EXPECT_EQ(curvature_radius(0.5 / r_eq, r_eq), 2.0 * r_eq);
  // The paper's rod at the middle of its side: the section's face is flat, the profile along z
  // an ellipse of half-axes a, c: κ = (0 + a/c²)/2, far below 1/(10 r_eq).
  const Superquadric rod = Superquadric::make(0.8, 0.8, 25.0, 2.0, 20.0);
  EXPECT_NEAR(mean_curvature(rod, Vec3{{0.8, 0.0, 0.0}}) / (0.5 * 0.8 / (25.0 * 25.0)), 1.0, 1e-12);
}

namespace {

DemSystem<3> ellipsoid_on_floor(ContactRadius radius, double r, const Vec3& x) {
  DemSettings<3> s;
  s.time_step = 1e-6;
  s.threads = 1;
  s.shaped = true;
  s.grain = Superquadric::make(1.0, 0.6, 1.7, 2.0, 2.0);
  s.contact_radius = radius;
  DemSystem<3> sys(s);
  sys.add_material({1e8, 0.3, 2500});
  const ContactSettings c = frictional_contacts(0.4, 0.05, 0.5);
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, {kInf, 0.0, 0.0}, c);
  sys.set_walls(floor_walls<3>());
  sys.add_particle(x, r, 0);
  return sys;
}

}  // namespace

// In the engine: an ellipsoid (1 : 0.6 : 1.7, r = 1 mm) at rest on the floor on the end of its
// short axis, pressed 1 % of it in: the floor's Hertz force with the mean-curvature radius over the
// force with the volume-equivalent one is √(R_κ / R_eq), R_κ = 2 / (b/a² + b/c²) (at rest the
// force is the elastic one, F ∝ √R δ^{3/2}), to 1e-12; and two touching spheres give the same
// forces with either option, to 1e-12 relative (1/κ is the radius).
TEST(MeanCurvature, EngineUsesTheCurvatureRadius) {
  const double r = 1e-3, a = r, b = 0.6 * r, c = 1.7 * r;
  const Vec3 x = v<3>(0.0, 0.99 * b, 0.0);
  const auto eq = ellipsoid_on_floor(ContactRadius::Equivalent, r, x);
  const auto mc = ellipsoid_on_floor(ContactRadius::MeanCurvature, r, x);
  const double r_eq = std::cbrt(a * b * c), r_k = 2.0 / (b / (a * a) + b / (c * c));
  const double f_eq = eq.wall_normal_force(0), f_mc = mc.wall_normal_force(0);
  ASSERT_GT(f_eq, 0.0);
  EXPECT_NEAR(f_mc / f_eq, std::sqrt(r_k / r_eq), 1e-12);

  auto spheres = [&](ContactRadius radius) {
    DemSettings<3> s;
    s.time_step = 1e-6;
    s.threads = 1;
    s.shaped = true;
    s.contact_radius = radius;
    DemSystem<3> sys(s);
    sys.add_material({1e8, 0.3, 2500});
    const ContactSettings cs = frictional_contacts(0.4, 0.05, 0.5);
    sys.set_pair_settings(0, 0, cs);
    sys.set_wall_settings(0, {kInf, 0.0, 0.0}, cs);
    sys.set_walls(floor_walls<3>());
    sys.add_particle(v<3>(0.0, 0.00099, 0.0), 1e-3, 0, v<3>(0.05, -0.02, 0.01),
                     v<3>(5.0, -10.0, 30.0));
    sys.add_particle(v<3>(0.0019, 0.0012, 0.0008), 1.2e-3, 0, v<3>(-0.1, 0.0, -0.02),
                     v<3>(-20.0, 8.0, -50.0));
    return sys;
  };
  DemSystem<3> se = spheres(ContactRadius::Equivalent), sm = spheres(ContactRadius::MeanCurvature);
  for (int k = 0; k < 50; ++k) {
    se.step();
    sm.step();
    for (std::size_t i = 0; i < 2; ++i) {
      const double fs = norm(se.particles().f[i]) + 1e-30;
      EXPECT_LE(norm(se.particles().f[i] - sm.particles().f[i]), 1e-12 * fs) << k << " " << i;
    }
  }
}

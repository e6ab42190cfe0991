// The shaped grains' contact solves (docs/dem.md "Shaped grains") against a tightly converged
// reference of the same definition, computed independently here in long double: the midway
// point by Newton's method on the residual evaluated in long double (the gauge's gradient from
// its closed form, the Jacobian by central differences of it), iterated to round-off from the
// solver's own answer; the exit distances by bisection on the gauge along the normal. Random
// placements and orientations, blockiness 2, 4 and 20, several aspect ratios, overlaps from 0.01
// to 15 % of the distance of first touch, cold and warm starts: overlap, normal and contact
// points to 1e-9 of the smallest half-axis.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "granflow/dem/shape/exit_solve.hpp"
#include "granflow/dem/shape/quaternion.hpp"
#include "granflow/dem/shape/superellipse_contact.hpp"
#include "granflow/dem/shape/superquadric_contact.hpp"
#include "shape_test_util.hpp"

using namespace granflow;
using namespace granflow::dem;
using granflow::dem::test::random_rotation;
using granflow::dem::test::scientific;

namespace {

using Real = long double;

template <int N>
using VecL = std::array<Real, N>;

/// Solves the N × N system m z = rhs by Gaussian elimination with partial pivoting.
template <int N>
VecL<N> solve(std::array<VecL<N>, N> m, VecL<N> rhs) {
  for (int col = 0; col < N; ++col) {
    int best = col;
    for (int r = col + 1; r < N; ++r)
      if (std::abs(m[r][col]) > std::abs(m[best][col])) best = r;
    std::swap(m[col], m[best]);
    std::swap(rhs[col], rhs[best]);
    for (int r = col + 1; r < N; ++r) {
      const Real f = m[r][col] / m[col][col];
      for (int k = col; k < N; ++k) m[r][k] -= f * m[col][k];
      rhs[r] -= f * rhs[col];
    }
  }
  VecL<N> z{};
  for (int col = N - 1; col >= 0; --col) {
    Real s = rhs[col];
    for (int k = col + 1; k < N; ++k) s -= m[col][k] * z[k];
    z[col] = s / m[col][col];
  }
  return z;
}

/// A grain for the reference: its gauge G and gradient in world components at a world point,
/// in long double.
template <int D>
struct RefGrain {
  VecL<D> centre;
  std::array<VecL<D>, D> r;  // body → world, rows
  VecL<D> half;              // half-axes
  Real n1, n2;               // 2D: n2 is the blockiness (n1 unused)

  VecL<D> to_body(const VecL<D>& x) const {
    VecL<D> b{};
    for (int k = 0; k < D; ++k)
      for (int l = 0; l < D; ++l) b[k] += r[l][k] * (x[l] - centre[l]);
    return b;
  }
  /// G (nested norm in 3D, the superellipse's in 2D) and ∇G in the body frame.
  Real body_gauge(const VecL<D>& p, VecL<D>& g) const {
    VecL<D> s;
    for (int k = 0; k < D; ++k) s[k] = std::abs(p[k]) / half[k];
    const Real R = std::pow(std::pow(s[0], n2) + std::pow(s[1], n2), 1 / n2);
    Real G = R, dGdR = 1;
    if constexpr (D == 3) {
      G = std::pow(std::pow(R, n1) + std::pow(s[2], n1), 1 / n1);
      dGdR = std::pow(R / G, n1 - 1);
      g[2] = std::copysign(std::pow(s[2] / G, n1 - 1), p[2]) / half[2];
    }
    for (int k = 0; k < 2; ++k)
      g[k] = R > 0 ? dGdR * std::copysign(std::pow(s[k] / R, n2 - 1), p[k]) / half[k] : 0;
    return G;
  }
  Real gauge(const VecL<D>& x, VecL<D>& g) const {
    VecL<D> gb;
    const Real G = body_gauge(to_body(x), gb);
    for (int k = 0; k < D; ++k) {
      g[k] = 0;
      for (int l = 0; l < D; ++l) g[k] += r[k][l] * gb[l];
    }
    return G;
  }
  Real gauge(const VecL<D>& x) const {
    VecL<D> g;
    return gauge(x, g);
  }
};

/// What the reference finds: the overlap, the normal (from j into i) and the two contact points
/// minus their centres.
template <int D>
struct RefContact {
  Real overlap;
  VecL<D> normal, arm_i, arm_j;
};

/// The midway point's residual (∇G_i + λ∇G_j, G_i − G_j) at (X, λ), the first D in units of
/// the size.
template <int D>
VecL<D + 1> residual(const RefGrain<D>& i, const RefGrain<D>& j, const VecL<D + 1>& z, Real size) {
  VecL<D> x, gi, gj;
  for (int k = 0; k < D; ++k) x[k] = z[k];
  const Real Gi = i.gauge(x, gi), Gj = j.gauge(x, gj);
  VecL<D + 1> r;
  for (int k = 0; k < D; ++k) r[k] = size * (gi[k] + z[D] * gj[k]);
  r[D] = Gi - Gj;
  return r;
}

/// The t where the line x + t e leaves the grain (G(x) < 1), by bisection to round-off.
template <int D>
Real exit_by_bisection(const RefGrain<D>& g, const VecL<D>& x, const VecL<D>& e, Real reach) {
  Real lo = 0, hi = reach;
  for (int it = 0; it < 200; ++it) {
    const Real mid = (lo + hi) / 2;
    VecL<D> y;
    for (int k = 0; k < D; ++k) y[k] = x[k] + mid * e[k];
    (g.gauge(y) < 1 ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

/// The reference contact from the start (x, λ): Newton with a central-difference Jacobian of the
/// long-double residual, 30 iterations (it converges to round-off in a few from the solver's
/// answer), then the normal and the exits.
template <int D>
RefContact<D> reference(const RefGrain<D>& i, const RefGrain<D>& j, VecL<D + 1> z, Real size,
                        Real reach) {
  for (int it = 0; it < 30; ++it) {
    const VecL<D + 1> r = residual<D>(i, j, z, size);
    std::array<VecL<D + 1>, D + 1> jac;
    for (int c = 0; c <= D; ++c) {
      const Real h = c < D ? 1e-8L * size : 1e-8L * z[D];
      VecL<D + 1> zp = z, zm = z;
      zp[c] += h;
      zm[c] -= h;
      const VecL<D + 1> rp = residual<D>(i, j, zp, size), rm = residual<D>(i, j, zm, size);
      for (int q = 0; q <= D; ++q) jac[q][c] = (rp[q] - rm[q]) / (2 * h);
    }
    VecL<D + 1> rhs;
    for (int q = 0; q <= D; ++q) rhs[q] = -r[q];
    const VecL<D + 1> dz = solve<D + 1>(jac, rhs);
    for (int q = 0; q <= D; ++q) z[q] += dz[q];
  }
  VecL<D> x, gi, gj, n, minus_n;
  for (int k = 0; k < D; ++k) x[k] = z[k];
  i.gauge(x, gi);
  j.gauge(x, gj);
  Real ni = 0, nj = 0, nn = 0;
  for (int k = 0; k < D; ++k) {
    ni += gi[k] * gi[k];
    nj += gj[k] * gj[k];
  }
  for (int k = 0; k < D; ++k) {
    n[k] = gj[k] / std::sqrt(nj) - gi[k] / std::sqrt(ni);
    nn += n[k] * n[k];
  }
  for (int k = 0; k < D; ++k) {
    n[k] /= std::sqrt(nn);
    minus_n[k] = -n[k];
  }
  const Real ti = exit_by_bisection<D>(i, x, minus_n, reach),
             tj = exit_by_bisection<D>(j, x, n, reach);
  RefContact<D> c;
  c.overlap = ti + tj;
  c.normal = n;
  for (int k = 0; k < D; ++k) {
    c.arm_i[k] = x[k] - ti * n[k] - i.centre[k];
    c.arm_j[k] = x[k] + tj * n[k] - j.centre[k];
  }
  return c;
}

RefGrain<2> ref_grain(const PlacedSection& s) {
  RefGrain<2> g;
  g.centre = {s.centre[0], s.centre[1]};
  g.r = {VecL<2>{s.turn.c, -s.turn.s}, VecL<2>{s.turn.s, s.turn.c}};
  g.half = {s.shape->a, s.shape->b};
  g.n1 = 2;
  g.n2 = s.shape->n;
  return g;
}

RefGrain<3> ref_grain(const PlacedGrain& s) {
  RefGrain<3> g;
  const Mat3 m = s.orientation.to_matrix();
  g.centre = {s.centre[0], s.centre[1], s.centre[2]};
  for (int k = 0; k < 3; ++k) g.r[k] = {m[k][0], m[k][1], m[k][2]};
  g.half = {s.shape->a, s.shape->b, s.shape->c};
  g.n1 = s.shape->n1;
  g.n2 = s.shape->n2;
  return g;
}

/// The largest difference of the solver's contact c from the reference, in units of `size`
/// (normal: absolute).
template <int D, class Contact>
double worst_difference(const Contact& c, const RefContact<D>& r, double size) {
  double worst = std::abs(static_cast<double>(c.overlap - r.overlap)) / size;
  for (int k = 0; k < D; ++k) {
    worst = std::max(worst, std::abs(static_cast<double>(c.normal[k] - r.normal[k])));
    worst = std::max(worst, std::abs(static_cast<double>(c.arm_i[k] - r.arm_i[k])) / size);
    worst = std::max(worst, std::abs(static_cast<double>(c.arm_j[k] - r.arm_j[k])) / size);
  }
  return worst;
}

/// An overlap fraction, log-uniform over 1e-4 to 0.15.
double overlap_fraction(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return 1e-4 * std::pow(1500.0, u(rng));
}

/// The scaling at which two sections touch, for their centres one unit apart (proportional to
/// the distance): the largest u·(x_j − x_i)/(h_i(u) + h_j(−u)), sampled, for the placement only.
double section_touching_scale(const PlacedSection& i, const PlacedSection& j) {
  double best = 0.0;
  for (int s = 0; s < 20000; ++s) {
    const double phi = 2.0 * M_PI * s / 20000;
    const Vec2 u{{std::cos(phi), std::sin(phi)}};
    Vec2 p;
    const double h =
        i.shape->support(i.turn.to_body(u), p) + j.shape->support(j.turn.to_body(-u), p);
    best = std::max(best, dot(u, j.centre - i.centre) / h);
  }
  return best;
}

}  // namespace

TEST(Superellipse, ContactMatchesTightlyConvergedReference) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double n : {2.0, 4.0, 20.0}) {
    double worst = 0.0;
    int touching = 0;
    for (double aspect : {1.0, 0.6, 0.3}) {
      for (int k = 0; k < 40; ++k) {
        const double size = 1e-3;
        const Superellipse a = Superellipse::make(size, size * aspect, n);
        const Superellipse b = Superellipse::make(1.4 * size, 1.4 * size * (0.5 + 0.5 * u(rng)), n);
        const double phi = 2.0 * M_PI * u(rng);
        const Vec2 e{{std::cos(phi), std::sin(phi)}};
        PlacedSection i{&a, Vec2{{0.05, 0.02}}, 2.0 * M_PI * u(rng)};
        PlacedSection j{&b, i.centre + e, 2.0 * M_PI * u(rng)};
        j.centre = i.centre + e * ((1.0 - overlap_fraction(rng)) / section_touching_scale(i, j));
        // Cold, then warm from the same pair a step's motion earlier.
        WarmStart warm{};
        PlacedSection earlier{&b, j.centre + Vec2{{1e-6, -5e-7}}, j.turn};
        section_pair_contact(i, earlier, &warm);
        const SectionContact cold = section_pair_contact(i, j);
        WarmStart w = warm;
        const SectionContact hot = section_pair_contact(i, j, &w);
        ASSERT_TRUE(cold.touching) << n << " " << aspect << " " << k;
        ASSERT_TRUE(hot.touching) << n << " " << aspect << " " << k;
        // Newton's answers (the search's are good to some 1e-6, and leave no warm start).
        ASSERT_FALSE(cold.fallback) << n << " " << aspect << " " << k;
        ASSERT_FALSE(hot.fallback) << n << " " << aspect << " " << k;
        ++touching;
        // The reference from the warm solve's answer (w: X minus the centres' midpoint, ...).
        const Vec2 mid = 0.5 * (i.centre + j.centre);
        const VecL<3> start{mid[0] + w[0], mid[1] + w[1], lambda_of_code(w[2])};
        const RefContact<2> r = reference<2>(ref_grain(i), ref_grain(j), start,
                                             std::min({a.a, a.b, b.a, b.b}), 2.0 * (a.rb + b.rb));
        const double smallest = std::min({a.a, a.b, b.a, b.b});
        const double dc = worst_difference<2>(cold, r, smallest);
        const double dh = worst_difference<2>(hot, r, smallest);
        EXPECT_LE(dc, 1e-9) << n << " " << aspect << " " << k << " cold";
        EXPECT_LE(dh, 1e-9) << n << " " << aspect << " " << k << " warm";
        worst = std::max({worst, dc, dh});
      }
    }
    EXPECT_EQ(touching, 120);
    RecordProperty("worst_relative_difference_n" + std::to_string(static_cast<int>(n)),
                   scientific(worst));
  }
}

TEST(Superquadric, ContactMatchesTightlyConvergedReference) {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Ellipsoids, the paper's rod, the circular rod, a general one (aspect ratios 0.4 to 17).
  const std::array<Superquadric, 4> shapes = {Superquadric::make(1e-3, 0.6e-3, 1.7e-3, 2.0, 2.0),
                                              Superquadric::make(1.5e-3, 1.5e-3, 25e-3, 2.0, 20.0),
                                              Superquadric::make(0.8e-3, 0.8e-3, 25e-3, 20.0, 2.0),
                                              Superquadric::make(1e-3, 0.7e-3, 0.4e-3, 4.0, 8.0)};
  for (std::size_t f = 0; f < shapes.size(); ++f) {
    double worst = 0.0;
    for (int k = 0; k < 40; ++k) {
      const Superquadric& a = shapes[f];
      const Superquadric b = a.scaled(0.8 + 0.6 * u(rng));
      std::normal_distribution<double> nd(0.0, 1.0);
      Vec3 e{{nd(rng), nd(rng), nd(rng)}};
      e = e / norm(e);
      PlacedGrain i{&a, Vec3{{0.05, 0.02, 0.01}}, random_rotation(rng)};
      PlacedGrain j{&b, i.centre + e, random_rotation(rng)};
      j.centre = i.centre + e * ((1.0 - overlap_fraction(rng)) / superquadric_touching_scale(i, j));
      WarmStart warm{};
      PlacedGrain earlier = j;
      earlier.centre += Vec3{{1e-6, -5e-7, 3e-7}};
      earlier.orientation = earlier.orientation * Quaternion::about_axis(0, 1e-4);
      superquadric_pair_contact(i, earlier, &warm);
      const GrainContact cold = superquadric_pair_contact(i, j);
      WarmStart w = warm;
      const GrainContact hot = superquadric_pair_contact(i, j, &w);
      ASSERT_TRUE(cold.touching) << f << " " << k;
      ASSERT_TRUE(hot.touching) << f << " " << k;
      // Newton's answers (the search's are good to some 1e-6, and leave no warm start).
      ASSERT_FALSE(cold.fallback) << f << " " << k;
      ASSERT_FALSE(hot.fallback) << f << " " << k;
      const double smallest = std::min({a.a, a.b, a.c, b.a, b.b, b.c});
      const Vec3 mid = 0.5 * (i.centre + j.centre);
      const VecL<4> start{mid[0] + w[0], mid[1] + w[1], mid[2] + w[2], lambda_of_code(w[3])};
      const RefContact<3> r =
          reference<3>(ref_grain(i), ref_grain(j), start, smallest, 2.0 * (a.rb + b.rb));
      const double dc = worst_difference<3>(cold, r, smallest);
      const double dh = worst_difference<3>(hot, r, smallest);
      EXPECT_LE(dc, 1e-9) << f << " " << k << " cold";
      EXPECT_LE(dh, 1e-9) << f << " " << k << " warm";
      worst = std::max({worst, dc, dh});
    }
    RecordProperty("worst_relative_difference_shape_" + std::to_string(f), scientific(worst));
  }
}

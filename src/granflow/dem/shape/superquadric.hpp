#pragma once
// The 3D grain: the superquadric (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 <= 1 in the grain's
// body frame (LIGGGHTS' convention: n2 shapes the x–y section, n1 the profile along z; docs/dem.md
// "Shaped grains"). As in 2D, contact detection works with its gauge
// G(p) = ((|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1)^(1/n1), homogeneous of degree one: the level
// set G = k is the grain scaled by k about its centre.
//
// G is a nested norm, G = N_n1(N_n2(x/a, y/b), z/c) with N_n(u, v) = (|u|^n + |v|^n)^(1/n), and
// every quantity here is computed from ratios |u|/N <= 1, so that no power overflows or underflows
// to a wrong result for exponents up to some 60, far from the centre or near the axes.
// Exponents must be at least 2 (below, the Hessian is unbounded on the axes).
#include <algorithm>
#include <array>
#include <cmath>

#include "granflow/core/vec.hpp"
#include "granflow/dem/shape/superellipse.hpp"

namespace granflow::dem {

/// A symmetric 3 × 3 matrix.
struct Sym3 {
  double xx = 0.0, yy = 0.0, zz = 0.0, xy = 0.0, xz = 0.0, yz = 0.0;
  double operator()(int i, int j) const {
    if (i == j) return i == 0 ? xx : (i == 1 ? yy : zz);
    const int s = i + j;  // 1: xy, 2: xz, 3: yz
    return s == 1 ? xy : (s == 2 ? xz : yz);
  }
};

/// The 2D norm N = (|u|^n + |v|^n)^(1/n) of (u, v) and its derivatives, written with the ratios
/// t = |u|/N, |v|/N: dN/du = sgn(u) t_u^(n−1), d²N/du² = (n − 1)(t_u^(n−2) − t_u^(2n−2))/N,
/// d²N/du dv = −(n − 1) N_u N_v / N (the superellipse's formulas, superellipse.hpp).
/// `curv` holds N times the second derivatives, finite also where N → 0.
struct NestedNorm {
  double N = 0.0;
  double du = 0.0, dv = 0.0;               // first derivatives
  double cuu = 0.0, cvv = 0.0, cuv = 0.0;  // N × second derivatives
  double tu2 = 0.0, tv2 = 0.0;             // t^(n−2)

  static NestedNorm of(double u, double v, double n) {
    NestedNorm r;
    const double au = std::abs(u), av = std::abs(v), m = std::max(au, av);
    if (!(m > 0.0)) {
      // The axis itself: N = 0, its directional derivatives do not exist; zero is what the
      // products in the chain rule need (for n = 2 the curvature of the circle stays).
      r.tu2 = r.tv2 = n == 2.0 ? 1.0 : 0.0;
      r.cuu = r.cvv = n == 2.0 ? 1.0 : 0.0;
      return r;
    }
    const double im = 1.0 / m;
    const double ru = au * im, rv = av * im;  // one of them is 1
    r.N = m * root_of(power_of(ru, n) + power_of(rv, n), n);
    const double iN = 1.0 / r.N;
    const double tu = au * iN, tv = av * iN;
    r.tu2 = power_of(tu, n - 2.0);
    r.tv2 = power_of(tv, n - 2.0);
    const double tu1 = r.tu2 * tu, tv1 = r.tv2 * tv;
    r.du = std::copysign(tu1, u);
    r.dv = std::copysign(tv1, v);
    r.cuu = (n - 1.0) * (r.tu2 - tu1 * tu1);
    r.cvv = (n - 1.0) * (r.tv2 - tv1 * tv1);
    r.cuv = -(n - 1.0) * r.du * r.dv;
    return r;
  }
};

struct Superquadric {
  double a = 1.0, b = 1.0, c = 1.0;  // half-axes along the body's x, y, z
  double n1 = 2.0;                   // blockiness of the profile along z
  double n2 = 2.0;                   // blockiness of the x–y section
  double rb = 1.0;                   // bounding radius (see bounding_radius_of)

  /// The grain with half-axes a, b, c and exponents n1, n2, its bounding radius computed.
  static Superquadric make(double a, double b, double c, double n1, double n2) {
    Superquadric s{a, b, c, n1, n2, 1.0};
    s.rb = s.bounding_radius_of();
    return s;
  }
  /// The same grain scaled by k.
  Superquadric scaled(double k) const { return Superquadric{k * a, k * b, k * c, n1, n2, k * rb}; }

  /// G(p) in the body frame.
  double gauge(const Vec3& p) const {
    const double r = NestedNorm::of(p[0] / a, p[1] / b, n2).N;
    return NestedNorm::of(r, p[2] / c, n1).N;
  }
  /// G(p) and its gradient g.
  double gauge(const Vec3& p, Vec3& g) const {
    const double ia = 1.0 / a, ib = 1.0 / b, ic = 1.0 / c;
    const NestedNorm in = NestedNorm::of(p[0] * ia, p[1] * ib, n2);
    const NestedNorm out = NestedNorm::of(in.N, p[2] * ic, n1);
    g = Vec3{{out.du * in.du * ia, out.du * in.dv * ib, out.dv * ic}};
    return out.N;
  }
  /// G(p), its gradient g and Hessian H (p != 0). With R = N_n2(x/a, y/b) and
  /// G = N_n1(R, z/c), the chain rule: ∂²G/∂s_x² = G_RR R_x² + G_R R_xx, ∂²G/∂s_x∂s_y =
  /// G_RR R_x R_y + G_R R_xy, ∂²G/∂s_x∂s_z = G_Rz R_x, ∂²G/∂s_z² = G_zz (s = x/a, y/b, z/c),
  /// where G_R R_xx = (R/G)^(n1−2) (R R_xx)/G stays finite on the z axis. (The reciprocals of
  /// a, b, c and G once, rather than a division per term: this runs a few times per contact and
  /// step.)
  void gauge(const Vec3& p, double& G, Vec3& g, Sym3& H) const {
    const double ia = 1.0 / a, ib = 1.0 / b, ic = 1.0 / c;
    const NestedNorm in = NestedNorm::of(p[0] * ia, p[1] * ib, n2);
    const NestedNorm out = NestedNorm::of(in.N, p[2] * ic, n1);
    G = out.N;
    g = Vec3{{out.du * in.du * ia, out.du * in.dv * ib, out.dv * ic}};
    const double iG = 1.0 / G;
    const double inner = out.tu2 * iG;  // G_R / R, by (R/G)^(n1−2)/G
    const double outer = out.cuu * iG;
    H.xx = (outer * in.du * in.du + inner * in.cuu) * ia * ia;
    H.yy = (outer * in.dv * in.dv + inner * in.cvv) * ib * ib;
    H.xy = (outer * in.du * in.dv + inner * in.cuv) * ia * ib;
    H.xz = out.cuv * iG * in.du * ia * ic;
    H.yz = out.cuv * iG * in.dv * ib * ic;
    H.zz = out.cvv * iG * ic * ic;
  }

  /// The support function h(u) = max over the grain of u·p, and the point where it is reached.
  /// The dual of a nested norm is the nested dual norm (Hölder in each level): with the
  /// conjugate exponents m = n/(n − 1), h(u) = N_m1(N_m2(a u_x, b u_y), c u_z); the point is
  /// ∇h(u), by the same chain rule: p_x = a sgn(u_x) (Q/h)^(m1−1) (|a u_x|/Q)^(m2−1), ...
  /// with Q = N_m2(a u_x, b u_y) (u need not be a unit vector: h is homogeneous of degree one).
  double support(const Vec3& u, Vec3& point) const {
    const double m1 = n1 / (n1 - 1.0), m2 = n2 / (n2 - 1.0);
    const double wx = a * u[0], wy = b * u[1], wz = c * u[2];
    const double ax = std::abs(wx), ay = std::abs(wy), az = std::abs(wz);
    const double mq = std::max(ax, ay);
    const double Q =
        mq > 0.0 ? mq * std::pow(std::pow(ax / mq, m2) + std::pow(ay / mq, m2), 1.0 / m2) : 0.0;
    const double mh = std::max(Q, az);
    if (!(mh > 0.0)) {
      point = Vec3{};
      return 0.0;
    }
    const double h = mh * std::pow(std::pow(Q / mh, m1) + std::pow(az / mh, m1), 1.0 / m1);
    const double outer = std::pow(Q / h, m1 - 1.0);
    const double px = Q > 0.0 ? outer * std::pow(ax / Q, m2 - 1.0) : 0.0;
    const double py = Q > 0.0 ? outer * std::pow(ay / Q, m2 - 1.0) : 0.0;
    point = Vec3{{std::copysign(a * px, u[0]), std::copysign(b * py, u[1]),
                  std::copysign(c * std::pow(az / h, m1 - 1.0), u[2])}};
    return h;
  }

  /// Over the octant x, y, z >= 0 of the grain, the Dirichlet-type integral (x = a X, ...; the
  /// section at height Z is a superellipse of radius (1 − Z^n1)^(1/n1), whose quadrant integral is
  /// docs/dem.md's; then t = Z^n1):
  ///   ∫ X^p Y^q Z^r = B((p+1)/n2, (q+1)/n2) / (n2 (p+q+2)) · B((r+1)/n1, (p+q+2)/n1 + 1) / n1.
  /// The same as Jaklič, Leonardis & Solina (2000, "Segmentation and Recovery of Superquadrics",
  /// ch. 2) with ε1 = 2/n1, ε2 = 2/n2.
  double octant_integral(double p, double q, double r) const {
    return std::beta((p + 1.0) / n2, (q + 1.0) / n2) / (n2 * (p + q + 2.0)) *
           std::beta((r + 1.0) / n1, (p + q + 2.0) / n1 + 1.0) / n1;
  }
  /// Volume (4abc/(n1 n2)) B(1/n2, 1/n2) B(1/n1, 2/n1 + 1) (4/3 π abc for n1 = n2 = 2).
  double volume() const { return 8.0 * a * b * c * octant_integral(0.0, 0.0, 0.0); }
  /// ∫x² dV, ∫y² dV, ∫z² dV over the grain.
  Vec3 second_moments() const {
    const double abc8 = 8.0 * a * b * c;
    return Vec3{{abc8 * a * a * octant_integral(2.0, 0.0, 0.0),
                 abc8 * b * b * octant_integral(0.0, 2.0, 0.0),
                 abc8 * c * c * octant_integral(0.0, 0.0, 2.0)}};
  }
  /// The principal moments of inertia of the grain of density ρ about its body axes
  /// (ρ ∫(y² + z²), ρ ∫(x² + z²), ρ ∫(x² + y²); the axes are principal by symmetry).
  Vec3 principal_inertia(double rho) const {
    const Vec3 m = second_moments();
    return Vec3{{rho * (m[1] + m[2]), rho * (m[0] + m[2]), rho * (m[0] + m[1])}};
  }
  /// The radius of the sphere of the same volume.
  double equivalent_radius() const { return std::cbrt(volume() * 3.0 / (4.0 * M_PI)); }

  /// The largest distance of the surface from the centre. A surface point is
  /// (a R X, b R Y, c Z) with (X, Y) on the unit n2-superellipse and (R, Z) on the unit
  /// n1-superellipse (R, Z >= 0); for each R the largest a²X² + b²Y² is r2², r2 the bounding
  /// radius of the section, so the answer is the bounding radius of the superellipse with
  /// half-axes r2, c and blockiness n1 (both from superellipse.hpp, padded there; max(r2, c)
  /// for the ellipse n1 = 2).
  double bounding_radius_of() const {
    const double r2 = Superellipse::make(a, b, n2).rb;
    return n1 == 2.0 ? std::max(r2, c) : Superellipse::make(r2, c, n1).rb;
  }
};

}  // namespace granflow::dem

#pragma once
// The 2D grain section: the superellipse |x/a|^n + |y/b|^n <= 1 in the grain's body frame, the
// z = 0 section of the superquadric (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 <= 1 (n = n2;
// docs/dem.md "Shaped grains"). Contact detection works with its gauge
// G(p) = (|x/a|^n + |y/b|^n)^(1/n), homogeneous of degree one (G(k p) = k G(p)): the level set
// G = k is the section scaled by k about its centre, and G − 1 is a distance-like measure.
#include <algorithm>
#include <array>
#include <cmath>

#include "granflow/core/vec.hpp"

namespace granflow::dem {

/// A symmetric 2 × 2 matrix [xx, xy; xy, yy].
struct Sym2 {
  double xx = 0.0, xy = 0.0, yy = 0.0;
};

/// Whether e is a whole number in [0, 64], k = e: then powers are taken by repeated squaring
/// (the usual blockiness 2, 4, 8, 20: a few multiplications instead of a pow). The test is by
/// conversion, not std::round, which is a library call on the baseline x86-64.
inline bool small_whole(double e, unsigned& k) {
  if (!(e >= 0.0 && e <= 64.0)) return false;
  k = static_cast<unsigned>(e);
  return static_cast<double>(k) == e;
}

/// s^e for s >= 0: repeated squaring when e is small_whole, else std::pow.
inline double power_of(double s, double e) {
  unsigned k;
  if (!small_whole(e, k)) return std::pow(s, e);
  double r = 1.0, b = s;
  for (unsigned m = k; m != 0; m >>= 1) {
    if (m & 1u) r *= b;
    b *= b;
  }
  return r;
}

/// x^e and y^e (x, y >= 0) as power_of, the two by one loop: the gauges need both coordinates'
/// powers, whose products then interleave rather than wait on each other.
inline void powers_of(double x, double y, double e, double& px, double& py) {
  unsigned k;
  if (!small_whole(e, k)) {
    px = std::pow(x, e);
    py = std::pow(y, e);
    return;
  }
  double rx = 1.0, ry = 1.0, bx = x, by = y;
  for (unsigned m = k; m != 0; m >>= 1) {
    if (m & 1u) {
      rx *= bx;
      ry *= by;
    }
    bx *= bx;
    by *= by;
  }
  px = rx;
  py = ry;
}

/// u^(1/n) for u >= 0: the square root for n = 2 (some four times quicker than std::pow),
/// else std::pow (exp(log(u)/n) measured slower in the contact solve).
inline double root_of(double u, double n) {
  if (n == 2.0) return std::sqrt(u);
  return std::pow(u, 1.0 / n);
}

/// The binomial coefficients of (1 + ε)^(1/n) to ε³ for root_near (a solve uses them a few
/// dozen times; computed once per shape).
struct RootSeries {
  bool whole = false;  // n a whole number in [0, 64] (else root_near takes root_of)
  double c1 = 0.0, c2 = 0.0, c3 = 0.0;
  static RootSeries of(double n) {
    RootSeries r;
    unsigned k;
    r.whole = small_whole(n, k);
    r.c1 = 1.0 / n;
    r.c2 = 0.5 * r.c1 * (r.c1 - 1.0);
    r.c3 = r.c2 * (r.c1 - 2.0) / 3.0;
    return r;
  }
};

/// u^(1/n) for u >= 0 from an estimate r > 0 of it, for whole n (series: RootSeries::of(n)):
/// with ε = u / r^n − 1, r (1 + ε)^(1/n) by the binomial series to ε³, whose remainder is about
/// ε⁴/(4n) (some 1e-18 for |ε| <= 1e-4; r^n by repeated squaring costs a fifth of a pow). From
/// an estimate off by up to |ε| = 0.05 the series is applied twice (the first leaves some 1e-7,
/// the second round off); root_of where ε is larger or n not whole. An estimate of exactly 1
/// (the exit solves') needs neither the power nor the division.
inline double root_near(double u, double n, double r, const RootSeries& series) {
  if (!series.whole) return root_of(u, n);
  for (int pass = 0; pass < 2; ++pass) {
    const double e = (r == 1.0 ? u : u / power_of(r, n)) - 1.0;
    if (!(std::abs(e) <= 0.05)) return root_of(u, n);
    r *= 1.0 + e * (series.c1 + e * (series.c2 + e * series.c3));
    if (std::abs(e) <= 1e-4) break;
  }
  return r;
}

struct Superellipse {
  double a = 1.0, b = 1.0;    // half-axes along the body's x and y
  double n = 2.0;             // blockiness (2: ellipse; large: a rounded rectangle)
  double rb = 1.0;            // bounding radius (see bounding_radius_of)
  double ia = 1.0, ib = 1.0;  // 1/a and 1/b (the gauges multiply by them a few times a solve)
  RootSeries series = RootSeries::of(2.0);  // root_near's coefficients for n

  /// The section with half-axes a, b and blockiness n, its bounding radius computed.
  static Superellipse make(double a, double b, double n) {
    Superellipse s{a, b, n, 1.0, 1.0 / a, 1.0 / b, RootSeries::of(n)};
    s.rb = s.bounding_radius_of();
    return s;
  }
  /// The same section scaled by k (half-axes and bounding radius).
  Superellipse scaled(double k) const {
    const double ka = k * a, kb = k * b;
    return Superellipse{ka, kb, n, k * rb, 1.0 / ka, 1.0 / kb, series};
  }

  /// G(p), its gradient g and Hessian H in the body frame (p != 0):
  /// with s_k = |p_k|/a_k, u = Σ s_k^n, G = u^{1/n}, w_k = sgn(p_k) s_k^{n−1}/a_k:
  /// g_k = (G/u) w_k, H_kl = (n − 1)(G/u)(δ_kl s_k^{n−2}/a_k² − w_k w_l/u).
  /// (One division, 1/u, rather than one per term: this runs a few times per contact and step.)
  /// `guess`, if positive, is an estimate of G (from the last Newton point): the root is then
  /// refined from it (root_near) instead of taken by a pow.
  void gauge(const Vec2& p, double& G, Vec2& g, Sym2& H, double guess = 0.0) const {
    const double sx = std::abs(p[0]) * ia, sy = std::abs(p[1]) * ib;
    double px2, py2;
    powers_of(sx, sy, n - 2.0, px2, py2);
    const double px1 = px2 * sx, py1 = py2 * sy;
    const double u = px1 * sx + py1 * sy, iu = 1.0 / u;
    G = guess > 0.0 ? root_near(u, n, guess, series) : root_of(u, n);
    const double wx = std::copysign(px1 * ia, p[0]), wy = std::copysign(py1 * ib, p[1]);
    const double gu = G * iu;
    g = Vec2{{gu * wx, gu * wy}};
    const double c = (n - 1.0) * gu, ciu = c * iu;
    H.xx = c * px2 * ia * ia - ciu * wx * wx;
    H.yy = c * py2 * ib * ib - ciu * wy * wy;
    H.xy = -ciu * wx * wy;
  }
  double gauge(const Vec2& p) const { return root_of(power_sum(p), n); }

  /// u = |x/a|^n + |y/b|^n = G^n (no root: whole powers only for whole n).
  double power_sum(const Vec2& p) const {
    return power_of(std::abs(p[0]) * ia, n) + power_of(std::abs(p[1]) * ib, n);
  }
  /// u at p and its first and second derivatives along the direction e:
  /// ∇u·e = n Σ sgn(p_k) s_k^{n−1} e_k/a_k, eᵀ∇∇u e = n (n − 1) Σ s_k^{n−2} (e_k/a_k)².
  double power_sum_along(const Vec2& p, const Vec2& e, double& slope, double& curvature) const {
    const double sx = std::abs(p[0]) * ia, sy = std::abs(p[1]) * ib;
    double px2, py2;
    powers_of(sx, sy, n - 2.0, px2, py2);
    const double px1 = px2 * sx, py1 = py2 * sy;
    const double ex = e[0] * ia, ey = e[1] * ib;
    slope = n * (std::copysign(px1, p[0]) * ex + std::copysign(py1, p[1]) * ey);
    curvature = n * (n - 1.0) * (px2 * ex * ex + py2 * ey * ey);
    return px1 * sx + py1 * sy;
  }
  /// G at p near the boundary (its root refined from 1, root_near) and its first and second
  /// derivatives along e, from u's: G' = G u'/(n u), G'' = G (u'' + (1/n − 1) u'²/u)/(n u).
  double gauge_along(const Vec2& p, const Vec2& e, double& slope, double& curvature) const {
    double du, ddu;
    const double u = power_sum_along(p, e, du, ddu);
    const double G = root_near(u, n, 1.0, series), iu = 1.0 / u, c = G * iu / n;
    slope = c * du;
    curvature = c * (ddu + (series.c1 - 1.0) * du * du * iu);
    return G;
  }

  /// The support function h(u) = max over the section of u·p (u a unit vector), and the point
  /// where it is reached: the dual norm, with q = n/(n − 1),
  /// h = (|a u_x|^q + |b u_y|^q)^{1/q}, p_k = a_k sgn(u_k) |a_k u_k|^{q−1} / h^{q−1}.
  double support(const Vec2& u, Vec2& point) const {
    const double q = n / (n - 1.0);
    const double ax = std::abs(a * u[0]), by = std::abs(b * u[1]);
    const double tx = ax > 0.0 ? std::pow(ax, q - 1.0) : 0.0;
    const double ty = by > 0.0 ? std::pow(by, q - 1.0) : 0.0;
    const double h = std::pow(tx * ax + ty * by, 1.0 / q);
    const double hq = std::pow(h, q - 1.0);
    point = Vec2{{std::copysign(a * tx / hq, u[0]), std::copysign(b * ty / hq, u[1])}};
    return h;
  }

  /// Area (2 a b / n) B(1/n, 1/n) (π a b for n = 2).
  double area() const { return 2.0 * a * b / n * std::beta(1.0 / n, 1.0 / n); }
  /// The radius of the disk of the same area, √(area/π) (R* of the contact laws).
  double equivalent_radius() const { return std::sqrt(area() / M_PI); }
  /// ∫ (x² + y²) dA = (a b / n)(a² + b²) B(3/n, 1/n) (π a⁴/2 for a disk).
  double polar_moment() const { return a * b / n * (a * a + b * b) * std::beta(3.0 / n, 1.0 / n); }
  /// The largest distance of the boundary from the centre: a 2^{1/2 − 1/n} for a = b;
  /// otherwise the maximum over the parametrised boundary, sampled finely and padded by
  /// 1e-6 (its error is far below that).
  double bounding_radius_of() const {
    if (a == b) return a * std::pow(2.0, std::max(0.0, 0.5 - 1.0 / n)) * (1.0 + 1e-12);
    double best = std::max(a, b);
    constexpr int kSamples = 4096;
    for (int k = 0; k <= kSamples; ++k) {
      const double t = 0.5 * M_PI * k / kSamples;
      const double x = a * std::pow(std::cos(t), 2.0 / n), y = b * std::pow(std::sin(t), 2.0 / n);
      best = std::max(best, std::hypot(x, y));
    }
    return best * (1.0 + 1e-6);
  }
};

/// Rotation by angle θ (body → world) as its cosine and sine.
struct Turn2 {
  double c = 1.0, s = 0.0;
  Turn2() = default;
  explicit Turn2(double theta) : c(std::cos(theta)), s(std::sin(theta)) {}
  Vec2 to_world(const Vec2& p) const { return Vec2{{c * p[0] - s * p[1], s * p[0] + c * p[1]}}; }
  Vec2 to_body(const Vec2& p) const { return Vec2{{c * p[0] + s * p[1], -s * p[0] + c * p[1]}}; }
  /// R H Rᵀ.
  Sym2 to_world(const Sym2& h) const {
    // R H: rows (c h_xx − s h_xy, c h_xy − s h_yy), (s h_xx + c h_xy, s h_xy + c h_yy)
    const double r00 = c * h.xx - s * h.xy, r01 = c * h.xy - s * h.yy;
    const double r10 = s * h.xx + c * h.xy, r11 = s * h.xy + c * h.yy;
    return Sym2{r00 * c - r01 * s, r10 * c - r11 * s, r10 * s + r11 * c};
  }
};

}  // namespace granflow::dem

#include "granflow/dem/shape/superellipse_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "granflow/dem/shape/exit_solve.hpp"
#include "granflow/dem/shape/farthest_from_axis.hpp"

namespace granflow::dem {

namespace {

constexpr int kMaxNewton = 40;
constexpr int kMaxHalvings = 12;
constexpr double kTolerance = 1e-12;  // residual, in units of the smaller grain's size

/// G, ∇G and the Hessian of a placed grain at the world point X, in world components.
struct WorldGauge {
  double G;
  Vec2 g;
  Sym2 H;
};

/// `guess`, if positive, estimates G there (Superellipse::gauge).
[[gnu::always_inline]] inline WorldGauge world_gauge(const PlacedSection& s, const Turn2& r,
                                                     const Vec2& x, double guess = 0.0) {
  WorldGauge w;
  Vec2 gb;
  Sym2 hb;
  s.shape->gauge(r.to_body(x - s.centre), w.G, gb, hb, guess);
  w.g = r.to_world(gb);
  w.H = r.to_world(hb);
  return w;
}

/// φ(t) = G(x + t e) − 1 along a line from x (e a unit vector) for exit_newton_both: convex, nearly
/// linear near the boundary (its root refined from 1: whole powers only there).
struct ExitLine {
  const Superellipse* shape;
  Vec2 p0, eb;  // x and e in the grain's body frame
  ExitLine(const PlacedSection& s, const Turn2& r, const Vec2& x, const Vec2& e)
      : shape(s.shape), p0(r.to_body(x - s.centre)), eb(r.to_body(e)) {}
  double operator()(double t, double& slope, double& curvature) const {
    return shape->gauge_along(p0 + t * eb, eb, slope, curvature) - 1.0;
  }
};

/// eᵀ H e.
double along(const Sym2& h, const Vec2& e) {
  return h.xx * e[0] * e[0] + 2.0 * h.xy * e[0] * e[1] + h.yy * e[1] * e[1];
}

/// Fills the contact from the midway point X (G_i(X) = G_j(X) = k < 1), its normal and both
/// gauges there.
SectionContact finish_pair(const PlacedSection& i, const Turn2& ri, const PlacedSection& j,
                           const Turn2& rj, const Vec2& x, const Vec2& normal, const WorldGauge& wi,
                           const WorldGauge& wj, double scale) {
  SectionContact c;
  c.touching = true;
  c.normal = normal;
  const double ti0 = quadratic_exit_estimate(wi.G, -dot(wi.g, normal), along(wi.H, normal));
  const double tj0 = quadratic_exit_estimate(wj.G, dot(wj.g, normal), along(wj.H, normal));
  // Where the line X + t n leaves each grain (G = 1), X inside both: Newton from the
  // second-order start, whose iterates converge from outside after the first step.
  double ti = ti0, tj = tj0;
  exit_newton_both(ti, tj, scale, ExitLine(i, ri, x, -normal), ExitLine(j, rj, x, normal));
  c.overlap = ti + tj;
  c.arm_i = x - ti * normal - i.centre;
  c.arm_j = x + tj * normal - j.centre;
  return c;
}

/// The gauge at x + dx from its value, gradient and Hessian at x, to second order in dx.
WorldGauge stepped(const WorldGauge& w, const Vec2& dx) {
  const Vec2 hdx{{w.H.xx * dx[0] + w.H.xy * dx[1], w.H.xy * dx[0] + w.H.yy * dx[1]}};
  WorldGauge s = w;
  s.G += dot(w.g, dx) + 0.5 * dot(hdx, dx);
  s.g = w.g + hdx;
  return s;
}

/// The second-order estimate of G at x + dx from the gauge at x, G + ∇G·dx + dxᵀH dx/2.
double predicted(const WorldGauge& w, const Vec2& dx) {
  const Vec2 hdx{{w.H.xx * dx[0] + w.H.xy * dx[1], w.H.xy * dx[0] + w.H.yy * dx[1]}};
  return w.G + dot(w.g, dx) + 0.5 * dot(hdx, dx);
}

/// Whether the two grains' bounding rectangles (the superellipse lies inside [−a, a] × [−b, b])
/// are apart along one of their four axes.
bool boxes_apart(const PlacedSection& i, const Turn2& ri, const PlacedSection& j, const Turn2& rj) {
  const Vec2 d = j.centre - i.centre;
  const Vec2 axes[4] = {ri.to_world({{1, 0}}), ri.to_world({{0, 1}}), rj.to_world({{1, 0}}),
                        rj.to_world({{0, 1}})};
  for (const Vec2& u : axes) {
    const Vec2 ui = ri.to_body(u), uj = rj.to_body(u);
    const double ext = i.shape->a * std::abs(ui[0]) + i.shape->b * std::abs(ui[1]) +
                       j.shape->a * std::abs(uj[0]) + j.shape->b * std::abs(uj[1]);
    if (std::abs(dot(u, d)) > ext) return true;
  }
  return false;
}

/// The Newton step (dx, dλ) of the midway-point conditions, the bordered system
///   [A   b] [dx]   [r1]
///   [cᵀ  0] [dλ] = [r2],   A = H_i + λ H_j (symmetric), b = ∇G_j, c = ∇G_i − ∇G_j,
/// by Cramer's rule: every term of a determinant has the same unit, so for three unknowns the
/// rule is as good as elimination, without its pivot search. False if singular. (A alone is
/// singular for circles, whose Hessians both vanish along the centre line; the border is not.)
bool newton_step(const Sym2& A, const Vec2& b, const Vec2& c, const Vec2& r1, double r2, Vec2& dx,
                 double& dl) {
  const double det = b[0] * (A.xy * c[1] - A.yy * c[0]) - b[1] * (A.xx * c[1] - A.xy * c[0]);
  if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  // The determinants with the first, second and third column replaced by (r1, r2).
  const double d0 = b[0] * (r1[1] * c[1] - A.yy * r2) - b[1] * (r1[0] * c[1] - A.xy * r2);
  const double d1 = b[1] * (r1[0] * c[0] - A.xx * r2) - b[0] * (r1[1] * c[0] - A.xy * r2);
  const double d2 = A.xx * (A.yy * r2 - r1[1] * c[1]) - A.xy * (A.xy * r2 - r1[1] * c[0]) +
                    r1[0] * (A.xy * c[1] - A.yy * c[0]);
  dx = Vec2{{d0 * inv, d1 * inv}};
  dl = d2 * inv;
  return std::isfinite(dx[0]) && std::isfinite(dx[1]) && std::isfinite(dl);
}

}  // namespace

SectionContact section_pair_contact(const PlacedSection& i, const PlacedSection& j,
                                    WarmStart* warm) {
  SectionContact none;
  const Vec2 d = j.centre - i.centre;
  const double dist = norm(d);
  auto forget = [&] {
    if (warm) *warm = WarmStart{};
  };
  SectionContact apart;
  apart.rejected = true;
  if (dist >= i.shape->rb + j.shape->rb) {
    forget();
    return apart;
  }
  const Turn2& ri = i.turn;
  const Turn2& rj = j.turn;
  if (boxes_apart(i, ri, j, rj)) {
    forget();
    return apart;
  }
  const double scale = std::min({i.shape->a, i.shape->b, j.shape->a, j.shape->b});
  const Vec2 mid = 0.5 * (i.centre + j.centre);

  Vec2 x;
  double lambda;
  WorldGauge wi, wj;
  if (warm && has_warm_start(*warm)) {
    // Start from this pair's last solve, extrapolated; its k the estimate of both gauges there.
    const std::array<double, 4> z = warm_start_point<2>(*warm, scale);
    x = mid + Vec2{{z[0], z[1]}};
    lambda = lambda_of_code(z[2]);
    wi = world_gauge(i, ri, x, z[3]);
    wj = world_gauge(j, rj, x, z[3]);
  } else {
    // Start: the centre-line point x_i + t d where G_i = G_j (G is linear along rays from each
    // centre, so both are known there: t G_i(x_j) = (1 − t) G_j(x_i)).
    const double gi_at_j = i.shape->gauge(ri.to_body(d));
    const double gj_at_i = j.shape->gauge(rj.to_body(-d));
    const double t = gj_at_i / (gi_at_j + gj_at_i);
    x = i.centre + t * d;
    wi = world_gauge(i, ri, x, t * gi_at_j);
    wj = world_gauge(j, rj, x, (1.0 - t) * gj_at_i);
    lambda = norm(wi.g) / norm(wj.g);
  }
  // The merit ||r||² of the residual (r1 in units of the smaller grain's size) at the gauges
  // wi, wj; a trial point's gauges are kept for the next iteration when it is taken.
  auto merit = [&](const WorldGauge& a, const WorldGauge& b, double l) {
    const Vec2 r1 = a.g + l * b.g;
    return norm2(r1) * scale * scale + (a.G - b.G) * (a.G - b.G);
  };
  int it = 0;
  bool converged = false;
  double previous = 0.0;  // the last full step's length (relative_step_length), 0: none
  for (; it < kMaxNewton; ++it) {
    const Vec2 r1 = wi.g + lambda * wj.g;
    const double r2 = wi.G - wj.G;
    if (norm(r1) * scale <= kTolerance && std::abs(r2) <= kTolerance) {
      converged = true;
      break;
    }
    const Sym2 A{wi.H.xx + lambda * wj.H.xx, wi.H.xy + lambda * wj.H.xy,
                 wi.H.yy + lambda * wj.H.yy};
    Vec2 dx;
    double dl;
    if (!newton_step(A, wj.g, wi.g - wj.g, -1.0 * r1, -r2, dx, dl)) break;
    const double step = relative_step_length(dx, dl, lambda, scale);
    if (quadratic_done(step, previous, 1.0, kStepTolerance)) {
      // Converged: the step leaves an error below the tolerance; it is taken without evaluating
      // the gauges there, whose second-order update is as accurate.
      x += dx;
      lambda += dl;
      wi = stepped(wi, dx);
      wj = stepped(wj, dx);
      converged = true;
      ++it;
      break;
    }
    // Bounded step: at most half the smaller grain's size, λ kept positive.
    double alpha = 1.0;
    const double len = norm(dx);
    if (len > 0.5 * scale) alpha = 0.5 * scale / len;
    if (lambda + alpha * dl < 0.1 * lambda) alpha = 0.9 * lambda / -dl;
    const double m0 = norm2(r1) * scale * scale + r2 * r2;
    int halvings = 0;
    WorldGauge ti, tj;
    for (;; alpha *= 0.5, ++halvings) {
      if (halvings == kMaxHalvings) break;
      const Vec2 y = x + alpha * dx;
      ti = world_gauge(i, ri, y, predicted(wi, alpha * dx));
      tj = world_gauge(j, rj, y, predicted(wj, alpha * dx));
      if (merit(ti, tj, lambda + alpha * dl) < m0) break;
    }
    if (halvings == kMaxHalvings) break;
    previous = alpha == 1.0 ? step : 0.0;
    x += alpha * dx;
    lambda += alpha * dl;
    wi = ti;
    wj = tj;
  }
  if (!converged) {
    forget();
    SectionContact c = section_pair_contact_by_search(i, j);
    c.iterations = it;
    c.fallback = true;
    return c;
  }
  const Vec2 gi = wi.g, gj = wj.g;
  const double k = wi.G;
  if (warm) *warm = next_warm_start({x[0] - mid[0], x[1] - mid[1], lambda_code(lambda), k}, *warm);
  if (!(k < 1.0)) {
    none.iterations = it;
    return none;
  }
  // The normal from both gradients (opposite at X): swapping i and j only flips its sign.
  Vec2 n = gj / norm(gj) - gi / norm(gi);
  n = n / norm(n);
  SectionContact c = finish_pair(i, ri, j, rj, x, n, wi, wj, scale);
  c.iterations = it;
  return c;
}

SectionContact section_pair_contact_by_search(const PlacedSection& i, const PlacedSection& j) {
  SectionContact none;
  const Vec2 d = j.centre - i.centre;
  const Turn2& ri = i.turn;
  const Turn2& rj = j.turn;
  const double scale = std::min({i.shape->a, i.shape->b, j.shape->a, j.shape->b});
  // 1. k(φ) = u·d / (h_i(u) + h_j(−u)), u = (cos φ, sin φ): the scaling at which the sections
  //    touch with u as their separating direction; the midway point's k is its maximum, found
  //    by sampling and golden section (k is well conditioned even where φ is not).
  auto k_of = [&](double phi) {
    const Vec2 u{{std::cos(phi), std::sin(phi)}};
    Vec2 p;
    const double hi = i.shape->support(ri.to_body(u), p);
    const double hj = j.shape->support(rj.to_body(-u), p);
    return dot(u, d) / (hi + hj);
  };
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  // The maximum (minimum with sign = −1) of f on [lo, hi] by golden section.
  auto golden_section = [&](auto&& f, double lo, double hi, double sign) {
    double x1 = hi - golden * (hi - lo), x2 = lo + golden * (hi - lo);
    double f1 = sign * f(x1), f2 = sign * f(x2);
    for (int it = 0; it < 120 && hi - lo > 0.0; ++it) {
      if (f1 < f2) {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + golden * (hi - lo);
        f2 = sign * f(x2);
      } else {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - golden * (hi - lo);
        f1 = sign * f(x1);
      }
    }
    return 0.5 * (lo + hi);
  };
  constexpr int kSamples = 720;
  const double base = std::atan2(d[1], d[0]);
  double best_phi = base, best_k = k_of(base);
  for (int s = 1; s < kSamples; ++s) {
    const double phi = base + 2.0 * M_PI * s / kSamples;
    const double k = k_of(phi);
    if (k > best_k) {
      best_k = k;
      best_phi = phi;
    }
  }
  const double step = 2.0 * M_PI / kSamples;
  const double phi = golden_section(k_of, best_phi - step, best_phi + step, 1.0);
  const double k = k_of(phi);
  if (!std::isfinite(k)) {
    none.resolved = false;
    return none;
  }
  if (!(k < 1.0)) return none;
  // 2. The midway point lies on the common tangent line of the scaled sections, through
  //    x_i + k s_i(u), where max(G_i, G_j) = k is least: a convex search along the line.
  const Vec2 u{{std::cos(phi), std::sin(phi)}}, tangent{{-u[1], u[0]}};
  Vec2 si;
  i.shape->support(ri.to_body(u), si);
  const Vec2 x0 = i.centre + k * ri.to_world(si);
  auto on_line = [&](double t) {
    const Vec2 y = x0 + t * tangent;
    return std::max(i.shape->gauge(ri.to_body(y - i.centre)),
                    j.shape->gauge(rj.to_body(y - j.centre)));
  };
  const double reach = 2.0 * std::max(i.shape->rb, j.shape->rb);
  const Vec2 x = x0 + golden_section(on_line, -reach, reach, -1.0) * tangent;
  return finish_pair(i, ri, j, rj, x, -u, world_gauge(i, ri, x), world_gauge(j, rj, x), scale);
}

SectionContact section_plane_contact(const PlacedSection& i, const Vec2& point,
                                     const Vec2& normal) {
  SectionContact c;
  const Turn2& r = i.turn;
  Vec2 s;
  const double h = i.shape->support(r.to_body(-normal), s);
  const double delta = h - dot(i.centre - point, normal);
  if (!(delta > 0.0)) return c;
  c.touching = true;
  c.normal = normal;
  c.overlap = delta;
  c.arm_i = r.to_world(s);
  return c;
}

SectionContact section_circle_contact(const PlacedSection& i, double radius) {
  SectionContact c;
  const Turn2& r = i.turn;
  const AxisFarthest far =
      farthest_from_axis(i.centre, std::min(i.shape->a, i.shape->b), [&](const Vec2& u, Vec2& p) {
        Vec2 s;
        i.shape->support(r.to_body(u), s);
        p = i.centre + r.to_world(s);
      });
  c.iterations = far.iterations;
  c.fallback = far.fallback;
  if (!far.finite) {
    c.resolved = false;
    return c;
  }
  const double delta = far.distance - radius;
  if (!(delta > 0.0)) return c;
  c.touching = true;
  c.normal = -far.point / far.distance;
  c.overlap = delta;
  c.arm_i = far.point - i.centre;
  return c;
}

}  // namespace granflow::dem

#include "granflow/dem/shape/superquadric_contact.hpp"

#include <algorithm>
#include <cmath>

#include "granflow/dem/shape/exit_solve.hpp"
#include "granflow/dem/shape/farthest_from_axis.hpp"

namespace granflow::dem {

namespace {

constexpr int kMaxNewton = 40;
constexpr int kMaxHalvings = 12;
constexpr double kTolerance = 1e-12;  // residual, in units of the smaller grain's size
constexpr double kMaxStep = 0.25;     // Newton's step in each grain's half-axes, at most

/// A placed grain with its rotation matrix (body → world; rows) computed once per solve.
struct Frame {
  const Superquadric* shape;
  Vec3 centre;
  Mat3 r;
  explicit Frame(const PlacedGrain& g)
      : shape(g.shape), centre(g.centre), r(g.orientation.to_matrix()) {}
  Vec3 to_world(const Vec3& v) const { return r * v; }
  Vec3 to_body(const Vec3& v) const {
    return Vec3{{r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
                 r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
                 r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2]}};
  }
  /// R H Rᵀ.
  Sym3 to_world(const Sym3& h) const {
    double m[3][3];  // R H
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        m[i][j] = r[i][0] * h(0, j) + r[i][1] * h(1, j) + r[i][2] * h(2, j);
    auto at = [&](int i, int j) {
      return m[i][0] * r[j][0] + m[i][1] * r[j][1] + m[i][2] * r[j][2];
    };
    return Sym3{at(0, 0), at(1, 1), at(2, 2), at(0, 1), at(0, 2), at(1, 2)};
  }
  double gauge(const Vec3& x) const { return shape->gauge(to_body(x - centre)); }
  /// The support function of the placed grain about its centre in the world direction u.
  double support(const Vec3& u, Vec3& point) const {
    Vec3 pb;
    const double h = shape->support(to_body(u), pb);
    point = to_world(pb);
    return h;
  }
};

/// G, ∇G and the Hessian of a placed grain at the world point X, in world components.
struct WorldGauge {
  double G;
  Vec3 g;
  Sym3 H;
};

WorldGauge world_gauge(const Frame& f, const Vec3& x) {
  WorldGauge w;
  Vec3 gb;
  Sym3 hb;
  f.shape->gauge(f.to_body(x - f.centre), w.G, gb, hb);
  w.g = f.to_world(gb);
  w.H = f.to_world(hb);
  return w;
}

/// φ(t) = G(x + t e) − 1 along a line from x (e a unit vector) for exit_newton_both: convex; its
/// curvature is left unknown.
struct ExitLine {
  const Superquadric* shape;
  Vec3 p0, eb;  // x and e in the grain's body frame
  ExitLine(const Frame& f, const Vec3& x, const Vec3& e)
      : shape(f.shape), p0(f.to_body(x - f.centre)), eb(f.to_body(e)) {}
  double operator()(double t, double& slope, double&) const {
    Vec3 g;
    const double phi = shape->gauge(p0 + t * eb, g) - 1.0;
    slope = dot(g, eb);
    return phi;
  }
};

/// eᵀ H e.
double along(const Sym3& h, const Vec3& e) {
  return h.xx * e[0] * e[0] + h.yy * e[1] * e[1] + h.zz * e[2] * e[2] +
         2.0 * (h.xy * e[0] * e[1] + h.xz * e[0] * e[2] + h.yz * e[1] * e[2]);
}

/// The length of the world vector v measured in the grain's half-axes, |(v_x/a, v_y/b, v_z/c)|
/// in its body frame. Newton's step is bounded in these units (kMaxStep) rather than by the
/// smallest half-axis: for rods side by side and slightly tilted the midway point lies near their
/// ends, up to ten diameters along the axis from the centre-line start, and a bound of a fraction
/// of the diameter takes tens of iterations to get there (and falls back). A quarter rather than
/// a half: longer steps let some solves of rods in random orientations wander off and fall back.
double length_in_half_axes(const Frame& f, const Vec3& v) {
  const Vec3 b = f.to_body(v);
  const Superquadric& s = *f.shape;
  return std::sqrt(b[0] * b[0] / (s.a * s.a) + b[1] * b[1] / (s.b * s.b) +
                   b[2] * b[2] / (s.c * s.c));
}

/// H v.
Vec3 times(const Sym3& h, const Vec3& v) {
  return Vec3{{h.xx * v[0] + h.xy * v[1] + h.xz * v[2], h.xy * v[0] + h.yy * v[1] + h.yz * v[2],
               h.xz * v[0] + h.yz * v[1] + h.zz * v[2]}};
}

/// The gauge at x + dx from its value, gradient and Hessian at x, to second order in dx.
WorldGauge stepped(const WorldGauge& w, const Vec3& dx) {
  const Vec3 hdx = times(w.H, dx);
  WorldGauge s = w;
  s.G += dot(w.g, dx) + 0.5 * dot(hdx, dx);
  s.g = w.g + hdx;
  return s;
}

/// Fills the contact from the midway point X, its normal and both gauges there.
GrainContact finish_pair(const Frame& i, const Frame& j, const Vec3& x, const Vec3& normal,
                         const WorldGauge& wi, const WorldGauge& wj, double k, double scale) {
  GrainContact c;
  c.touching = true;
  c.normal = normal;
  c.scale_k = k;
  const double ti0 = quadratic_exit_estimate(wi.G, -dot(wi.g, normal), along(wi.H, normal));
  const double tj0 = quadratic_exit_estimate(wj.G, dot(wj.g, normal), along(wj.H, normal));
  // Where the line X + t n leaves each grain (G = 1), X inside both: Newton from the
  // second-order start, whose iterates converge from outside after the first step.
  double ti = ti0, tj = tj0;
  exit_newton_both(ti, tj, scale, ExitLine(i, x, -normal), ExitLine(j, x, normal));
  c.overlap = ti + tj;
  c.arm_i = x - ti * normal - i.centre;
  c.arm_j = x + tj * normal - j.centre;
  return c;
}

/// Whether the grains' bounding boxes (the superquadric lies inside [−a, a] × [−b, b] × [−c, c])
/// are apart along one of the 15 separating axes of two boxes (faces, and edge cross products).
/// With `margin`, each box enlarged by margin/2 (for an axis u, margin |u| more in all).
/// Written in i's body frame, where j's axes are the columns of C = R_iᵀ R_j and every axis's
/// projections are entries of C (the usual form of the test: a sixth of the arithmetic of
/// rotating each axis into both frames; it runs for every listed pair and step).
bool boxes_apart(const Frame& i, const Frame& j, double margin = 0.0) {
  const Vec3 t = i.to_body(j.centre - i.centre);
  const double ea[3] = {i.shape->a, i.shape->b, i.shape->c};
  const double eb[3] = {j.shape->a, j.shape->b, j.shape->c};
  double c[3][3], ac[3][3];
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q) {
      c[p][q] = i.r[0][p] * j.r[0][q] + i.r[1][p] * j.r[1][q] + i.r[2][p] * j.r[2][q];
      ac[p][q] = std::abs(c[p][q]);
    }
  for (int k = 0; k < 3; ++k) {
    // i's face axis k, then j's.
    const double ri = ea[k], rj = eb[0] * ac[k][0] + eb[1] * ac[k][1] + eb[2] * ac[k][2];
    if (std::abs(t[k]) > ri + rj + margin) return true;
    const double si = ea[0] * ac[0][k] + ea[1] * ac[1][k] + ea[2] * ac[2][k], sj = eb[k];
    const double tk = t[0] * c[0][k] + t[1] * c[1][k] + t[2] * c[2][k];
    if (std::abs(tk) > si + sj + margin) return true;
  }
  for (int p = 0; p < 3; ++p) {
    const int p1 = (p + 1) % 3, p2 = (p + 2) % 3;
    for (int q = 0; q < 3; ++q) {
      const int q1 = (q + 1) % 3, q2 = (q + 2) % 3;
      // The axis A_p × B_q, of squared length 1 − C_pq²; parallel edges: covered by the faces.
      const double len2 = 1.0 - c[p][q] * c[p][q];
      if (!(len2 > 1e-12)) continue;
      const double dist = std::abs(t[p2] * c[p1][q] - t[p1] * c[p2][q]);
      const double ri = ea[p1] * ac[p2][q] + ea[p2] * ac[p1][q];
      const double rj = eb[q1] * ac[p][q2] + eb[q2] * ac[p][q1];
      const double pad = margin > 0.0 ? margin * std::sqrt(len2) : 0.0;
      if (dist > ri + rj + pad) return true;
    }
  }
  return false;
}

/// Solves the 4 × 4 system m z = rhs by Gaussian elimination with partial pivoting; false if
/// singular.
bool solve4(double m[4][4], double rhs[4], double z[4]) {
  int perm[4] = {0, 1, 2, 3};
  for (int col = 0; col < 4; ++col) {
    int best = col;
    for (int r = col + 1; r < 4; ++r)
      if (std::abs(m[perm[r]][col]) > std::abs(m[perm[best]][col])) best = r;
    std::swap(perm[col], perm[best]);
    const double piv = m[perm[col]][col];
    if (!(std::abs(piv) > 0.0) || !std::isfinite(piv)) return false;
    for (int r = col + 1; r < 4; ++r) {
      const double f = m[perm[r]][col] / piv;
      for (int k = col; k < 4; ++k) m[perm[r]][k] -= f * m[perm[col]][k];
      rhs[perm[r]] -= f * rhs[perm[col]];
    }
  }
  for (int col = 3; col >= 0; --col) {
    double s = rhs[perm[col]];
    for (int k = col + 1; k < 4; ++k) s -= m[perm[col]][k] * z[k];
    z[col] = s / m[perm[col]][col];
  }
  return std::isfinite(z[0]) && std::isfinite(z[1]) && std::isfinite(z[2]) && std::isfinite(z[3]);
}

/// A unit vector normal to the unit vector n, and a second one completing the right-handed frame.
void tangents(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 helper = std::abs(n[0]) < 0.6 ? Vec3{{1.0, 0.0, 0.0}} : Vec3{{0.0, 1.0, 0.0}};
  t1 = cross(n, helper);
  t1 = t1 / norm(t1);
  t2 = cross(n, t1);
}

/// The minimum of f on [lo, hi] by golden section (f convex), to 60 reductions (3e-13 of the
/// interval); returns the argument and sets `value`.
template <class F>
double golden_minimum(F&& f, double lo, double hi, double& value) {
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - golden * (hi - lo), x2 = lo + golden * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 60; ++it) {
    if (f1 > f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + golden * (hi - lo);
      f2 = f(x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - golden * (hi - lo);
      f1 = f(x1);
    }
  }
  value = std::min(f1, f2);
  return f1 < f2 ? x1 : x2;
}

/// The minimum of the convex f(s, r) on the square of half-width w about (s0, r0) by nested golden
/// sections (the minimum over r of a convex function is convex in s).
template <class F>
double nested_minimum(F&& f, double s0, double r0, double w, double& s, double& r) {
  double value;
  auto over_r = [&](double sv) {
    double v;
    golden_minimum([&](double rv) { return f(sv, rv); }, r0 - w, r0 + w, v);
    return v;
  };
  s = golden_minimum(over_r, s0 - w, s0 + w, value);
  r = golden_minimum([&](double rv) { return f(s, rv); }, r0 - w, r0 + w, value);
  return value;
}

/// The search's first stage: the separating direction u (unit, from i towards j) where the scaled
/// grains touch, and k. In the plane u = d̂ + s t1 + r t2, k = |d| / h_M(u) with h_M convex.
double touching_direction(const Frame& i, const Frame& j, Vec3& direction) {
  const Vec3 d = j.centre - i.centre;
  const double dist = norm(d);
  const Vec3 dh = d / dist;
  Vec3 t1, t2;
  tangents(dh, t1, t2);
  auto h_m = [&](const Vec3& u) {
    Vec3 p;
    return i.support(u, p) + j.support(-u, p);
  };
  auto on_plane = [&](double s, double r) { return h_m(dh + s * t1 + r * t2); };
  // A Fibonacci sampling of the half sphere u·d > 0 for the start.
  constexpr int kSamples = 1024;
  const double spacing = std::sqrt(2.0 * M_PI / kSamples);
  const double turn = M_PI * (3.0 - std::sqrt(5.0));
  double s0 = 0.0, r0 = 0.0, best = on_plane(0.0, 0.0);
  for (int q = 0; q < kSamples; ++q) {
    const double z = (q + 0.5) / kSamples, rho = std::sqrt(1.0 - z * z), phi = q * turn;
    const double s = rho * std::cos(phi) / z, r = rho * std::sin(phi) / z;
    const double v = on_plane(s, r);
    if (v < best) {
      best = v;
      s0 = s;
      r0 = r;
    }
  }
  // The window: a few sample spacings, in plane units (d tan θ / dθ = 1 + tan² θ); widened and
  // moved while the minimum lies on its border.
  double w = 4.0 * spacing * (1.0 + s0 * s0 + r0 * r0);
  double s = s0, r = r0, value = best;
  for (int tries = 0; tries < 8; ++tries) {
    value = nested_minimum(on_plane, s0, r0, w, s, r);
    if (std::abs(s - s0) < 0.98 * w && std::abs(r - r0) < 0.98 * w) break;
    s0 = s;
    r0 = r;
    w *= 2.0;
  }
  const Vec3 u = dh + s * t1 + r * t2;
  direction = u / norm(u);
  return dist / value;
}

}  // namespace

GrainContact superquadric_pair_contact(const PlacedGrain& pi, const PlacedGrain& pj,
                                       WarmStart* warm) {
  GrainContact none;
  const Vec3 d = pj.centre - pi.centre;
  const double dist = norm(d);
  auto forget = [&] {
    if (warm) *warm = WarmStart{};
  };
  if (dist >= pi.shape->rb + pj.shape->rb) {
    forget();
    return none;
  }
  const Frame i(pi), j(pj);
  if (boxes_apart(i, j)) {
    forget();
    return none;
  }
  const double scale =
      std::min({i.shape->a, i.shape->b, i.shape->c, j.shape->a, j.shape->b, j.shape->c});
  const Vec3 mid = 0.5 * (i.centre + j.centre);

  Vec3 x;
  double lambda;
  if (warm && has_warm_start(*warm)) {
    // Start from this pair's last solve, extrapolated.
    const std::array<double, 4> z = warm_start_point<3>(*warm, scale);
    x = mid + Vec3{{z[0], z[1], z[2]}};
    lambda = lambda_of_code(z[3]);
  } else {
    // Start: the centre-line point where G_i = G_j (G is linear along rays from each centre).
    const double gi_at_j = i.gauge(j.centre), gj_at_i = j.gauge(i.centre);
    x = i.centre + (gj_at_i / (gi_at_j + gj_at_i)) * d;
    Vec3 gi, gj;
    i.shape->gauge(i.to_body(x - i.centre), gi);
    j.shape->gauge(j.to_body(x - j.centre), gj);
    lambda = norm(gi) / norm(gj);
  }
  // The merit ||r||² of the residual (r1 in units of the smaller grain's size); a trial point's
  // gauges are kept for the next iteration when it is taken.
  auto merit = [&](const WorldGauge& a, const WorldGauge& b, double l) {
    const Vec3 r1 = a.g + l * b.g;
    return norm2(r1) * scale * scale + (a.G - b.G) * (a.G - b.G);
  };
  WorldGauge wi = world_gauge(i, x), wj = world_gauge(j, x);
  int it = 0;
  bool converged = false;
  // Tries the step (dx, dl): bounded to a quarter of each grain along each of its body axes
  // (length_in_half_axes) with λ kept positive, then halved up to `halvings` times until the merit
  // decreases; takes it if it does.
  double previous = 0.0;  // the last whole Newton step's length (relative_step_length), 0: none
  bool whole = false;     // whether take_step took the whole step it was given
  auto take_step = [&](Vec3 dx, double dl, double m0, int halvings) {
    double alpha = 1.0;
    const double len = std::max(length_in_half_axes(i, dx), length_in_half_axes(j, dx));
    if (len > kMaxStep) alpha = kMaxStep / len;
    if (lambda + alpha * dl < 0.1 * lambda) alpha = 0.9 * lambda / -dl;
    for (int h = 0; h <= halvings; ++h, alpha *= 0.5) {
      const Vec3 y = x + alpha * dx;
      const WorldGauge ti = world_gauge(i, y), tj = world_gauge(j, y);
      if (merit(ti, tj, lambda + alpha * dl) < m0) {
        x = y;
        lambda += alpha * dl;
        wi = ti;
        wj = tj;
        whole = alpha == 1.0;
        return true;
      }
    }
    return false;
  };
  for (; it < kMaxNewton; ++it) {
    const Vec3 r1 = wi.g + lambda * wj.g;
    const double r2 = wi.G - wj.G;
    if (norm(r1) * scale <= kTolerance && std::abs(r2) <= kTolerance) {
      converged = true;
      break;
    }
    // The Jacobian of (r1, r2) in (X, λ).
    double jac[4][4];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) jac[r][c] = wi.H(r, c) + lambda * wj.H(r, c);
      jac[r][3] = wj.g[r];
      jac[3][r] = wi.g[r] - wj.g[r];
    }
    jac[3][3] = 0.0;
    const double m0 = merit(wi, wj, lambda);
    double m[4][4], rhs[4] = {-r1[0], -r1[1], -r1[2], -r2}, z[4];
    std::copy(&jac[0][0], &jac[0][0] + 16, &m[0][0]);
    if (solve4(m, rhs, z)) {
      const Vec3 dx{{z[0], z[1], z[2]}};
      const double step = relative_step_length(dx, z[3], lambda, scale);
      if (quadratic_done(step, previous, 1.0, kStepTolerance)) {
        // Converged: the step leaves an error below the tolerance; it is taken without
        // evaluating the gauges there, whose second-order update is as accurate.
        x += dx;
        lambda += z[3];
        wi = stepped(wi, dx);
        wj = stepped(wj, dx);
        converged = true;
        ++it;
        break;
      }
      if (take_step(dx, z[3], m0, kMaxHalvings)) {
        previous = whole ? step : 0.0;
        continue;
      }
    }
    previous = 0.0;
    // Newton's step failed: the Jacobian is near singular where both grains are nearly flat
    // (blocky faces, H ≈ 0 along them). Levenberg–Marquardt steps instead, descent directions of
    // the merit for every damping μ: (JᵀJ + μ tr(JᵀJ)/4 I) z = −Jᵀρ in the scaled unknowns
    // (X/scale, λ) and residual ρ = (scale r1, r2), μ growing tenfold until the merit decreases.
    double js[4][4];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        js[r][c] = jac[r][c] * (r < 3 ? scale : 1.0) * (c < 3 ? scale : 1.0);
    const double rho[4] = {scale * r1[0], scale * r1[1], scale * r1[2], r2};
    double normal_eq[4][4], grad[4], trace = 0.0;
    for (int r = 0; r < 4; ++r) {
      grad[r] = 0.0;
      for (int k = 0; k < 4; ++k) grad[r] -= js[k][r] * rho[k];
      for (int c = 0; c < 4; ++c) {
        normal_eq[r][c] = 0.0;
        for (int k = 0; k < 4; ++k) normal_eq[r][c] += js[k][r] * js[k][c];
      }
      trace += normal_eq[r][r];
    }
    bool stepped = false;
    for (double mu = 1e-8; mu <= 1e2 && !stepped; mu *= 10.0) {
      std::copy(&normal_eq[0][0], &normal_eq[0][0] + 16, &m[0][0]);
      for (int r = 0; r < 4; ++r) m[r][r] += 0.25 * mu * trace;
      std::copy(grad, grad + 4, rhs);
      if (!solve4(m, rhs, z)) continue;
      stepped = take_step(Vec3{{scale * z[0], scale * z[1], scale * z[2]}}, z[3], m0, 0);
    }
    if (!stepped) break;
  }
  if (!converged) {
    forget();
    GrainContact c = superquadric_pair_contact_by_search(pi, pj);
    c.iterations = it;
    c.fallback = true;
    return c;
  }
  const double k = wi.G;
  if (warm)
    *warm =
        next_warm_start({x[0] - mid[0], x[1] - mid[1], x[2] - mid[2], lambda_code(lambda)}, *warm);
  if (!(k < 1.0)) {
    none.iterations = it;
    none.scale_k = k;
    return none;
  }
  // The normal from both gradients (opposite at X): swapping i and j only flips its sign.
  Vec3 n = wj.g / norm(wj.g) - wi.g / norm(wi.g);
  n = n / norm(n);
  GrainContact c = finish_pair(i, j, x, n, wi, wj, k, scale);
  c.iterations = it;
  return c;
}

bool superquadric_boxes_apart(const PlacedGrain& i, const PlacedGrain& j, double margin) {
  return boxes_apart(Frame(i), Frame(j), margin);
}

double superquadric_touching_scale(const PlacedGrain& pi, const PlacedGrain& pj) {
  Vec3 u;
  return touching_direction(Frame(pi), Frame(pj), u);
}

GrainContact superquadric_pair_contact_by_search(const PlacedGrain& pi, const PlacedGrain& pj) {
  GrainContact none;
  const Frame i(pi), j(pj);
  const double scale =
      std::min({i.shape->a, i.shape->b, i.shape->c, j.shape->a, j.shape->b, j.shape->c});
  // 1. The separating direction u and the scaling k at which the grains touch.
  Vec3 u;
  const double k = touching_direction(i, j, u);
  if (!std::isfinite(k)) {
    none.resolved = false;
    return none;
  }
  none.scale_k = k;
  if (!(k < 1.0)) return none;
  // 2. The midway point lies on the common tangent plane of the scaled grains, through
  //    x_i + k s_i(u), where max(G_i, G_j) = k is least: a convex search over the plane.
  Vec3 si;
  i.support(u, si);
  const Vec3 x0 = i.centre + k * si;
  Vec3 e1, e2;
  tangents(u, e1, e2);
  auto on_plane = [&](double s, double r) {
    const Vec3 y = x0 + s * e1 + r * e2;
    return std::max(i.gauge(y), j.gauge(y));
  };
  const double reach = 2.0 * std::max(i.shape->rb, j.shape->rb);
  double s, r;
  nested_minimum(on_plane, 0.0, 0.0, reach, s, r);
  const Vec3 x = x0 + s * e1 + r * e2;
  return finish_pair(i, j, x, -u, world_gauge(i, x), world_gauge(j, x), k, scale);
}

GrainContact superquadric_plane_contact(const PlacedGrain& i, const Vec3& point,
                                        const Vec3& normal) {
  GrainContact c;
  Vec3 sb;
  const double h = i.shape->support(i.orientation.rotate_inverse(-normal), sb);
  const double delta = h - dot(i.centre - point, normal);
  if (!(delta > 0.0)) return c;
  c.touching = true;
  c.normal = normal;
  c.overlap = delta;
  c.arm_i = i.orientation.rotate(sb);
  return c;
}

GrainContact superquadric_cylinder_contact(const PlacedGrain& pi, double radius) {
  GrainContact c;
  const Frame f(pi);
  const Vec2 centre{{f.centre[0], f.centre[1]}};
  if (norm(centre) + f.shape->rb <= radius) return c;
  const double scale = std::min({f.shape->a, f.shape->b, f.shape->c});
  const AxisFarthest far = farthest_from_axis(centre, scale, [&](const Vec2& u, Vec2& p) {
    Vec3 s;
    f.support(Vec3{{u[0], u[1], 0.0}}, s);
    p = Vec2{{centre[0] + s[0], centre[1] + s[1]}};
  });
  c.iterations = far.iterations;
  c.fallback = far.fallback;
  if (!far.finite) {
    c.resolved = false;
    return c;
  }
  const double delta = far.distance - radius;
  if (!(delta > 0.0)) return c;
  Vec3 s;  // the farthest point's own support call again, for its z
  f.support(Vec3{{far.direction[0], far.direction[1], 0.0}}, s);
  c.touching = true;
  c.normal = Vec3{{-far.point[0] / far.distance, -far.point[1] / far.distance, 0.0}};
  c.overlap = delta;
  c.arm_i = s;
  return c;
}

}  // namespace granflow::dem

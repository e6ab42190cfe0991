#include "granflow/sph/scene_builders.hpp"

#include <cmath>
#include <numbers>

#include "granflow/core/error.hpp"

namespace granflow::sph {

namespace {
PlaneStress geostatic(double depth, double density, double gravity, double k0) {
  // PHYSICS.md §2 Initial stress: σ_yy = −ρ g depth, σ_xx = σ_zz = K0 σ_yy.
  const double syy = -density * gravity * std::max(depth, 0.0);
  return {k0 * syy, syy, k0 * syy, 0.0};
}
}  // namespace

SphScene build_column_scene(const ColumnSceneSpec& sp) {
  if (sp.particles_across_width < 2) throw InputError("SPH column: need at least 2 particles");
  SphScene sc;
  const int nx = sp.particles_across_width;
  const double dx = sp.width / nx;
  const int ny = std::max(1, static_cast<int>(std::floor(sp.height / dx + 0.5 + 1e-9)));
  const double dy = sp.height / ny;
  sc.spacing_x = dx;
  sc.spacing_y = dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = (i + 0.5) * dx, y = (j + 0.5) * dy;
      sc.position.push_back({{x, y}});
      sc.velocity.push_back({});
      sc.stress.push_back(geostatic(sp.height - y, sp.density, sp.gravity, sp.k0));
    }
  const int nl = sp.boundary_layers;
  const int nfloor = static_cast<int>(std::lround(sp.floor_length / dx));
  const double length = nfloor * dx;  // the end wall sits on the lattice
  const int wall_rows = ny + nl;
  auto add = [&](double x, double y, double nxn, double nyn, BoundaryMotion m) {
    sc.boundary_position.push_back({{x, y}});
    sc.boundary_normal.push_back({{nxn, nyn}});
    sc.boundary_motion.push_back(m);
  };
  for (int k = 0; k < nl; ++k)  // floor, under the walls too
    for (int i = -nl; i < nfloor + nl; ++i)
      add((i + 0.5) * dx, -(k + 0.5) * dy, 0.0, 1.0, BoundaryMotion::fixed);
  for (int k = 0; k < nl; ++k)
    for (int j = 0; j < wall_rows; ++j) {
      add(-(k + 0.5) * dx, (j + 0.5) * dy, 1.0, 0.0, BoundaryMotion::fixed);           // back
      add(length + (k + 0.5) * dx, (j + 0.5) * dy, -1.0, 0.0, BoundaryMotion::fixed);  // end
    }
  if (sp.with_gate)
    for (int k = 0; k < nl; ++k)
      for (int j = 0; j < wall_rows; ++j)
        add(sp.width + (k + 0.5) * dx, (j + 0.5) * dy, -1.0, 0.0, BoundaryMotion::gate);
  const double top = wall_rows * dy;
  sc.wall_lines.push_back({{{0.0, top}}, {{0.0, 0.0}}, {{length, 0.0}}, {{length, top}}});
  sc.wall_motion.push_back(BoundaryMotion::fixed);
  if (sp.with_gate) {
    sc.wall_lines.push_back({{{sp.width, 0.0}}, {{sp.width, top}}});
    sc.wall_motion.push_back(BoundaryMotion::gate);
  }
  const double margin = (nl + 1) * std::max(dx, dy);
  sc.domain_lo = {{-margin, -margin}};
  sc.domain_hi = {{length + margin, 20.0 * sp.height + margin}};
  return sc;
}

double drum_fill_level(double radius, double fraction) {
  // Area below the chord y = y_f: R² acos(−y_f/R) + y_f √(R² − y_f²).
  const double target = fraction * std::numbers::pi * radius * radius;
  double lo = -radius, hi = radius;
  for (int it = 0; it < 200; ++it) {
    const double y = 0.5 * (lo + hi);
    const double a =
        radius * radius * std::acos(-y / radius) + y * std::sqrt(radius * radius - y * y);
    (a < target ? lo : hi) = y;
  }
  return 0.5 * (lo + hi);
}

SphScene build_drum_scene(const DrumSceneSpec& sp) {
  SphScene sc;
  const double dx = sp.spacing, r = sp.radius;
  sc.spacing_x = sc.spacing_y = dx;
  const double yf = drum_fill_level(r, sp.fill_fraction);
  const int n = static_cast<int>(std::ceil(r / dx)) + 1;
  const double rin = r - 0.5 * dx;
  // Lattice aligned with the fill level: y = y_f − (k + ½)Δx, x = (i + ½)Δx.
  const int rows = static_cast<int>(std::ceil((yf + r) / dx)) + 1;
  for (int k = 0; k < rows; ++k) {
    const double y = yf - (k + 0.5) * dx;
    for (int i = -n; i <= n; ++i) {
      const double x = (i + 0.5) * dx;
      if (x * x + y * y > rin * rin) continue;
      sc.position.push_back({{x, y}});
      sc.velocity.push_back({});
      sc.stress.push_back(geostatic(yf - y, sp.density, sp.gravity, sp.k0));
    }
  }
  if (sc.position.empty()) throw InputError("SPH drum: the fill holds no particle");
  for (int k = 0; k < sp.boundary_layers; ++k) {
    const double rk = r + (k + 0.5) * dx;
    const int count = static_cast<int>(std::lround(2.0 * std::numbers::pi * rk / dx));
    for (int j = 0; j < count; ++j) {
      const double th = 2.0 * std::numbers::pi * (j + 0.5 * (k % 2)) / count;
      const double c = std::cos(th), s = std::sin(th);
      sc.boundary_position.push_back({{rk * c, rk * s}});
      sc.boundary_normal.push_back({{-c, -s}});
      sc.boundary_motion.push_back(BoundaryMotion::rotating);
    }
  }
  std::vector<Vec2> circle;
  for (int j = 0; j <= 128; ++j) {
    const double th = 2.0 * std::numbers::pi * j / 128;
    circle.push_back({{r * std::cos(th), r * std::sin(th)}});
  }
  sc.wall_lines.push_back(circle);
  sc.wall_motion.push_back(BoundaryMotion::rotating);
  const double outer = r + (sp.boundary_layers + 1) * dx;
  sc.domain_lo = {{-outer, -outer}};
  sc.domain_hi = {{outer, outer}};
  return sc;
}

}  // namespace granflow::sph

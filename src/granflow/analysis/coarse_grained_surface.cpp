#include "granflow/analysis/coarse_grained_surface.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "granflow/core/error.hpp"

namespace granflow {

namespace {

constexpr double kCut = 3.0;  // the kernel's support, in widths (Weinhart et al. 2012)

/// Solid area (2D) or volume per unit depth (3D) of each particle, the V_p of φ.
std::vector<double> particle_volumes(const ParticleFrame& frame, const RankReduction& ranks) {
  const std::size_t n = frame.size();
  auto radius = [&](std::size_t p) {
    return p < frame.extents.size() ? std::max(0.0, frame.extents[p]) : 0.0;
  };
  // The depth the particles span in 3D, over every process's part (each takes part in the
  // reduction, whether its own part needs the depth or not).
  double z_range[2] = {-std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()};  // −z_lo, z_hi
  if (frame.dimension == 3) {
    for (std::size_t p = 0; p < n; ++p) {
      z_range[0] = std::max(z_range[0], radius(p) - frame.positions[p][2]);
      z_range[1] = std::max(z_range[1], frame.positions[p][2] + radius(p));
    }
    ranks.max(z_range);
  }
  if (frame.volumes.size() == n) return frame.volumes;
  std::vector<double> v(n, 0.0);
  if (frame.dimension == 3) {
    // Spheres in a slab: their volume over the depth the particles span.
    const double z_lo = -z_range[0], z_hi = z_range[1];
    const double depth = z_hi > z_lo ? z_hi - z_lo : 1.0;
    for (std::size_t p = 0; p < n; ++p)
      v[p] = 4.0 / 3.0 * std::numbers::pi * std::pow(radius(p), 3) / depth;
  } else {
    for (std::size_t p = 0; p < n; ++p) v[p] = std::numbers::pi * radius(p) * radius(p);
  }
  return v;
}

/// Adds the cut Gaussian g(node − c) (and of the mirror image 2·wall − c) to `w` over the nodes
/// n0 + k·h, k < count; returns the first and one past the last node touched.
struct Span {
  std::size_t lo = 0, hi = 0;
};
Span add_weights(std::vector<double>& w, double n0, double h, std::size_t count, double c,
                 double wall, double width, double norm) {
  Span s{count, 0};
  const double reach = kCut * width;
  for (const double centre : {c, 2.0 * wall - c}) {
    const double a = std::ceil((centre - reach - n0) / h),
                 b = std::floor((centre + reach - n0) / h);
    const auto lo = static_cast<std::ptrdiff_t>(std::max(a, 0.0));
    const auto hi = static_cast<std::ptrdiff_t>(std::min(b, static_cast<double>(count) - 1.0));
    for (auto k = lo; k <= hi; ++k) {
      const double u = n0 + static_cast<double>(k) * h - centre;
      if (std::abs(u) >= reach) continue;
      w[static_cast<std::size_t>(k)] += norm * std::exp(-0.5 * u * u / (width * width));
    }
    if (lo <= hi) {
      s.lo = std::min(s.lo, static_cast<std::size_t>(lo));
      s.hi = std::max(s.hi, static_cast<std::size_t>(hi) + 1);
    }
  }
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

/// Per column, the index of the highest node with φ >= level (walking down), or −1.
std::vector<std::ptrdiff_t> top_nodes(const VolumeFractionField& f, double level) {
  std::vector<std::ptrdiff_t> top(f.nx, -1);
  for (std::size_t i = 0; i < f.nx; ++i)
    for (std::size_t j = f.ny; j-- > 0;)
      if (f.at(i, j) >= level) {
        top[i] = static_cast<std::ptrdiff_t>(j);
        break;
      }
  return top;
}

}  // namespace

VolumeFractionField volume_fraction(const ParticleFrame& frame, const CoarseGrainingSettings& s,
                                    const RankReduction& ranks) {
  if (!(s.width > 0.0) || !std::isfinite(s.width))
    throw InputError(fmt::format(
        "analysis.coarse_graining_width = {}: the kernel width must be a positive length in m",
        s.width));
  if (!(s.x_max > s.x_min))
    throw InputError(fmt::format("coarse-graining range [{}, {}] is empty", s.x_min, s.x_max));
  const double h = s.node_spacing > 0.0 ? s.node_spacing : 0.25 * s.width;
  const double reach = kCut * s.width;
  VolumeFractionField f;
  f.x0 = s.x_min;
  f.nx = static_cast<std::size_t>(std::ceil((s.x_max - s.x_min) / h - 1e-9)) + 1;
  f.dx = (s.x_max - s.x_min) / static_cast<double>(f.nx - 1);  // x_max is a node
  f.y0 = s.floor_y;
  f.dy = h;
  double y_top = s.floor_y;
  for (const auto& r : frame.positions)
    if (std::isfinite(r[1])) y_top = std::max(y_top, r[1]);
  y_top = ranks.max(y_top);
  f.ny = static_cast<std::size_t>(std::ceil((y_top + reach - s.floor_y) / h)) + 2;
  f.phi.assign(f.nx * f.ny, 0.0);

  // The 1D cut Gaussian's normalisation: ∫_{−3w}^{3w} g = 1.
  const double norm =
      1.0 / (std::sqrt(2.0 * std::numbers::pi) * s.width * std::erf(kCut / std::numbers::sqrt2));
  const std::vector<double> vol = particle_volumes(frame, ranks);
  std::vector<double> gx(f.nx, 0.0), gy(f.ny, 0.0);
  for (std::size_t p = 0; p < frame.size(); ++p) {
    const double x = frame.positions[p][0], y = frame.positions[p][1];
    if (!std::isfinite(x) || !std::isfinite(y) || !(vol[p] > 0.0)) continue;
    if (x + reach < s.x_min || x - reach > s.x_max) continue;
    const Span sx = add_weights(gx, f.x0, f.dx, f.nx, x, s.x_min, s.width, norm);
    const Span sy = add_weights(gy, f.y0, f.dy, f.ny, y, s.floor_y, s.width, norm);
    for (std::size_t i = sx.lo; i < sx.hi; ++i) {
      const double a = vol[p] * gx[i];
      double* col = f.phi.data() + i * f.ny;
      for (std::size_t j = sy.lo; j < sy.hi; ++j) col[j] += a * gy[j];
    }
    std::fill(gx.begin() + static_cast<std::ptrdiff_t>(sx.lo),
              gx.begin() + static_cast<std::ptrdiff_t>(std::max(sx.lo, sx.hi)), 0.0);
    std::fill(gy.begin() + static_cast<std::ptrdiff_t>(sy.lo),
              gy.begin() + static_cast<std::ptrdiff_t>(std::max(sy.lo, sy.hi)), 0.0);
  }
  ranks.sum(f.phi);
  return f;
}

double bulk_volume_fraction(const VolumeFractionField& f, double width) {
  if (f.phi.empty()) return 0.0;
  const double peak = *std::max_element(f.phi.begin(), f.phi.end());
  if (!(peak > 0.0)) return 0.0;
  // A provisional surface at half the peak; the interior lies 3w (the kernel's reach) below it
  // over the whole ±3w window in x, so its nodes see no free surface.
  const std::vector<std::ptrdiff_t> top = top_nodes(f, 0.5 * peak);
  const double reach = kCut * width;
  const auto wx = static_cast<std::ptrdiff_t>(std::ceil(reach / f.dx - 1e-9));
  const auto wy = static_cast<std::ptrdiff_t>(std::ceil(reach / f.dy - 1e-9));
  const auto nx = static_cast<std::ptrdiff_t>(f.nx);
  std::vector<double> interior, above_half;
  for (std::ptrdiff_t i = 0; i < nx; ++i) {
    std::ptrdiff_t lowest = std::numeric_limits<std::ptrdiff_t>::max();
    for (std::ptrdiff_t k = std::max<std::ptrdiff_t>(0, i - wx); k <= std::min(nx - 1, i + wx); ++k)
      lowest = std::min(lowest, top[static_cast<std::size_t>(k)]);
    const auto iu = static_cast<std::size_t>(i);
    for (std::ptrdiff_t j = 0; j <= top[iu]; ++j) {
      const double v = f.at(iu, static_cast<std::size_t>(j));
      if (v >= 0.5 * peak) above_half.push_back(v);
      if (lowest >= 0 && j <= lowest - wy) interior.push_back(v);
    }
  }
  return median(interior.empty() ? above_half : interior);
}

CoarseGrainedSurface coarse_grained_surface(const ParticleFrame& frame,
                                            const CoarseGrainingSettings& s,
                                            const RankReduction& ranks) {
  const VolumeFractionField f = volume_fraction(frame, s, ranks);
  CoarseGrainedSurface out;
  out.node_spacing = f.dx;
  out.bulk_fraction = bulk_volume_fraction(f, s.width);
  const double half = 0.5 * out.bulk_fraction;
  const std::vector<std::ptrdiff_t> top =
      half > 0.0 ? top_nodes(f, half) : std::vector<std::ptrdiff_t>(f.nx, -1);
  out.surface.x.resize(f.nx);
  out.surface.y.resize(f.nx);
  for (std::size_t i = 0; i < f.nx; ++i) {
    out.surface.x[i] = f.x(i);
    double y = s.floor_y;
    if (top[i] >= 0) {
      const auto j = static_cast<std::size_t>(top[i]);
      y = f.y(j);
      // φ(j) >= φ_b/2 > φ(j + 1): the crossing by linear interpolation between the two nodes.
      if (j + 1 < f.ny) y += f.dy * (f.at(i, j) - half) / (f.at(i, j) - f.at(i, j + 1));
    }
    out.surface.y[i] = y;
  }
  return out;
}

}  // namespace granflow

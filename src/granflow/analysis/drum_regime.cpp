#include "granflow/analysis/drum_regime.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "granflow/analysis/drum_surface.hpp"

namespace granflow {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// Per particle: 1 if no other particle's surface and not the wall lies within one own
/// diameter of its surface. A cell grid of cells >= the farthest pair that can matter
/// (e_i + e_j + 2 e_i <= 4 e_max) keeps this O(N).
std::vector<char> free_flight(const ParticleFrame& f, double radius) {
  const std::size_t n = f.size();
  std::vector<char> flying(n, 0);
  if (n == 0) return flying;
  double e_max = 0.0;
  for (double e : f.extents) e_max = std::max(e_max, e);
  const double cell = std::max(4.0 * e_max, 1e-9);
  const double lo = -radius - cell;
  const int m = static_cast<int>(std::ceil(2.0 * (radius + cell) / cell)) + 1;
  auto index = [&](double v) { return std::clamp(static_cast<int>((v - lo) / cell), 0, m - 1); };
  // Counting sort of the particles into cells (CSR).
  std::vector<int> start(static_cast<std::size_t>(m) * m + 1, 0), order(n);
  std::vector<int> home(n);
  for (std::size_t i = 0; i < n; ++i) {
    home[i] = index(f.positions[i][1]) * m + index(f.positions[i][0]);
    ++start[home[i] + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[fill[home[i]]++] = static_cast<int>(i);
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = f.positions[i][0], yi = f.positions[i][1], ei = f.extents[i];
    const double reach = 2.0 * ei;                            // one own diameter
    if (radius - std::hypot(xi, yi) - ei <= reach) continue;  // near the wall
    const int cx = index(xi), cy = index(yi);
    bool alone = true;
    for (int gy = std::max(0, cy - 1); alone && gy <= std::min(m - 1, cy + 1); ++gy)
      for (int gx = std::max(0, cx - 1); alone && gx <= std::min(m - 1, cx + 1); ++gx) {
        const int c = gy * m + gx;
        for (int k = start[c]; k < start[c + 1]; ++k) {
          const auto j = static_cast<std::size_t>(order[k]);
          if (j == i) continue;
          const double gap =
              std::hypot(f.positions[j][0] - xi, f.positions[j][1] - yi) - ei - f.extents[j];
          if (gap <= reach) {
            alone = false;
            break;
          }
        }
      }
    flying[i] = alone ? 1 : 0;
  }
  return flying;
}

}  // namespace

double ring_thickness(const RegimeGeometry& g) {
  return g.radius * (1.0 - std::sqrt(std::max(0.0, 1.0 - std::clamp(g.fill_fraction, 0.0, 1.0))));
}

RegimeIndicators regime_indicators(const ParticleFrame& frame, const RegimeGeometry& g) {
  RegimeIndicators ind;
  const std::size_t n = frame.size();
  double e_max = 0.0;
  for (double e : frame.extents) e_max = std::max(e_max, e);
  ind.band_width = std::max(2.0 * ring_thickness(g), 4.0 * e_max);
  ind.airborne = free_flight(frame, g.radius);
  if (n == 0) return ind;
  // Sectors at least two largest diameters long at the wall, so that a ring one grain thick
  // puts a centre in every one.
  const int sectors = std::clamp(
      static_cast<int>(2.0 * std::numbers::pi * g.radius / std::max(4.0 * e_max, 1e-12)), 4, 36);
  std::vector<char> covered(static_cast<std::size_t>(sectors), 0);
  const Field* vel = frame.find("velocity");
  const auto stride = vel != nullptr ? static_cast<std::size_t>(vel->components) : 0;
  const bool has_v = vel != nullptr && stride >= 2 && vel->values.size() >= stride * n;
  const double w_om = g.angular_velocity;
  double total = 0.0, band = 0.0, above = 0.0, flying = 0.0, lz = 0.0, i_body = 0.0, rel = 0.0;
  double wall_vt = 0.0, wall_body = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = frame.positions[i][0], y = frame.positions[i][1], e = frame.extents[i];
    const double w = std::pow(e, frame.dimension);
    const double r = std::hypot(x, y);
    total += w;
    if (g.radius - (r + e) <= ind.band_width) {
      band += w;
      const double a = std::atan2(y, x) + std::numbers::pi;  // [0, 2π]
      covered[std::min(sectors - 1, static_cast<int>(a / (2.0 * std::numbers::pi) * sectors))] = 1;
    }
    if (y > 0.0) above += w;
    if (ind.airborne[i]) flying += w;
    if (has_v) {
      const double vx = vel->values[i * stride], vy = vel->values[i * stride + 1];
      lz += w * (x * vy - y * vx);
      i_body += w * r * r;
      // The drum's body rotation at this point is ω ẑ × r = ω (−y, x).
      rel += w * std::hypot(vx + w_om * y, vy - w_om * x);
      if (g.radius - (r + e) <= 0.5 * e && r > 0.0) {
        wall_vt += w * (x * vy - y * vx) / r;
        wall_body += w * w_om * r;
      }
    }
  }
  int cov = 0;
  for (char c : covered) cov += c;
  ind.wall_coverage = static_cast<double>(cov) / sectors;
  ind.wall_band_fraction = band / total;
  ind.above_centre_fraction = above / total;
  ind.airborne_fraction = flying / total;
  ind.corotation = has_v && w_om != 0.0 && i_body > 0.0 ? lz / (w_om * i_body) : nan;
  ind.relative_speed = has_v ? rel / total : nan;
  ind.wall_slip = wall_body != 0.0 ? 1.0 - wall_vt / wall_body : nan;
  return ind;
}

bool is_ring(const RegimeIndicators& ind) {
  return ind.wall_coverage >= kRingFraction && ind.wall_band_fraction >= kRingFraction;
}

std::string regime_name(Regime r) {
  switch (r) {
    case Regime::slipping:
      return "slipping";
    case Regime::slumping:
      return "slumping";
    case Regime::rolling:
      return "rolling";
    case Regime::cascading:
      return "cascading";
    case Regime::cataracting:
      return "cataracting";
    case Regime::centrifuging:
      return "centrifuging";
    case Regime::none:
      break;
  }
  return "none";
}

bool has_free_surface(Regime r) {
  return r != Regime::none && r != Regime::centrifuging;
}

RegimeResult classify_regime(const RegimeEvidence& e, double angular_velocity,
                             const RegimeThresholds& t) {
  const RegimeIndicators& m = e.mean;
  if (e.frames == 0) return {Regime::none, "no frames"};
  if (angular_velocity == 0.0) return {Regime::none, "the drum does not turn (ω = 0)"};
  if (m.wall_coverage >= t.ring && m.wall_band_fraction >= t.ring)
    return {Regime::centrifuging,
            fmt::format("no free surface: the material is a ring on the wall ({:.0f} % of the "
                        "wall covered, {:.0f} % of the material within {:.3g} m of it); the angle, "
                        "surface and area are not defined",
                        100 * m.wall_coverage, 100 * m.wall_band_fraction, m.band_width)};
  if (std::isfinite(m.wall_slip) && m.wall_slip >= t.slip)
    return {Regime::slipping,
            fmt::format("the material on the wall moves at {:.2f} of the wall's speed (<= {:.2f}): "
                        "the wall slides under the bed",
                        1.0 - m.wall_slip, 1.0 - t.slip)};
  if (m.airborne_fraction >= t.airborne)
    return {Regime::cataracting,
            fmt::format("{:.1f} % of the material in free flight (>= {:.0f} %), left out of the "
                        "free surface",
                        100 * m.airborne_fraction, 100 * t.airborne)};
  if (e.quiet_fraction >= t.quiet)
    return {Regime::slumping,
            fmt::format("the bed rests in the drum's frame in {:.0f} % of the frames (>= {:.0f} "
                        "%): intermittent avalanches",
                        100 * e.quiet_fraction, 100 * t.quiet)};
  if (std::isfinite(e.surface_bend_deg) && e.surface_bend_deg >= e.bend_threshold_deg)
    return {Regime::cascading,
            fmt::format("continuous flow, S-shaped surface: the middle is {:.1f}° steeper than "
                        "the chord (>= {:.1f}°)",
                        e.surface_bend_deg, e.bend_threshold_deg)};
  return {Regime::rolling, fmt::format("continuous flow, flat surface (bend {:.1f}° < {:.1f}°)",
                                       e.surface_bend_deg, e.bend_threshold_deg)};
}

double surface_bend_deg(const std::vector<double>& x, const std::vector<double>& y,
                        double angular_velocity, double fit_fraction) {
  Profile p;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i)
    if (std::isfinite(y[i])) {
      p.x.push_back(x[i]);
      p.y.push_back(y[i]);
    }
  if (p.x.size() < 4) return nan;
  const double middle = dynamic_angle_deg(p, angular_velocity, fit_fraction);
  const double lo = p.x.front(), hi = p.x.back(), margin = 0.05 * (hi - lo);
  const double xa = lo + margin, xb = hi - margin;
  if (!(xb > xa)) return nan;
  auto at = [&](double xq) {  // linear interpolation on the profile
    const auto it = std::lower_bound(p.x.begin(), p.x.end(), xq);
    const std::size_t k = std::clamp<std::size_t>(it - p.x.begin(), 1, p.x.size() - 1);
    const double s = (xq - p.x[k - 1]) / (p.x[k] - p.x[k - 1]);
    return p.y[k - 1] + s * (p.y[k] - p.y[k - 1]);
  };
  const double sign = angular_velocity < 0.0 ? -1.0 : 1.0;
  const double chord = sign * std::atan((at(xb) - at(xa)) / (xb - xa)) * 180.0 / std::numbers::pi;
  return middle - chord;
}

}  // namespace granflow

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

/// The particles of a frame sorted into square cells over the drum (CSR), to find what lies
/// near a point.
class Cells {
 public:
  Cells(const ParticleFrame& f, double radius, double cell)
      : f_(f),
        cell_(cell),
        lo_(-radius - cell),
        m_(static_cast<int>(std::ceil(2.0 * (radius + cell) / cell)) + 1),
        start_(static_cast<std::size_t>(m_) * m_ + 1, 0),
        order_(f.size()) {
    std::vector<int> home(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      home[i] = index(f.positions[i][1]) * m_ + index(f.positions[i][0]);
      ++start_[home[i] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < f.size(); ++i) order_[fill[home[i]]++] = static_cast<int>(i);
  }

  /// Whether a particle other than `self` has its surface within `reach` of the surface of the
  /// disk (x, y, e); reach + e + the largest extent must not exceed the cell.
  bool any_near(double x, double y, double e, double reach, std::size_t self) const {
    const int cx = index(x), cy = index(y);
    for (int gy = std::max(0, cy - 1); gy <= std::min(m_ - 1, cy + 1); ++gy)
      for (int gx = std::max(0, cx - 1); gx <= std::min(m_ - 1, cx + 1); ++gx) {
        const int c = gy * m_ + gx;
        for (int k = start_[c]; k < start_[c + 1]; ++k) {
          const auto j = static_cast<std::size_t>(order_[k]);
          if (j == self) continue;
          const double gap =
              std::hypot(f_.positions[j][0] - x, f_.positions[j][1] - y) - e - f_.extents[j];
          if (gap <= reach) return true;
        }
      }
    return false;
  }

 private:
  int index(double v) const { return std::clamp(static_cast<int>((v - lo_) / cell_), 0, m_ - 1); }
  const ParticleFrame& f_;
  double cell_, lo_;
  int m_;
  std::vector<int> start_, order_;
};

/// Per particle: 1 if no other particle's surface and not the wall lies within one own
/// diameter of its surface. Cells >= the farthest pair that can matter (e_i + e_j + 2 e_i <=
/// 4 e_max, e_max over every process's particles) keep this O(N). A particle alone among this
/// process's own may have neighbours among another's, across its brick's faces: those few are
/// shown to every process, each says whether one of its particles is near, and the answers are
/// combined.
std::vector<char> free_flight(const ParticleFrame& f, double radius, double e_max,
                              const RankReduction& ranks) {
  const std::size_t n = f.size();
  std::vector<char> flying(n, 0);
  const Cells cells(f, radius, std::max(4.0 * e_max, 1e-9));
  std::vector<double> alone;  // x, y, e of each particle alone here
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = f.positions[i][0], yi = f.positions[i][1], ei = f.extents[i];
    const double reach = 2.0 * ei;                            // one own diameter
    if (radius - std::hypot(xi, yi) - ei <= reach) continue;  // near the wall
    if (cells.any_near(xi, yi, ei, reach, i)) continue;
    flying[i] = 1;
    which.push_back(i);
    alone.insert(alone.end(), {xi, yi, ei});
  }
  const RankReduction::Gathered all = ranks.gather(alone);
  const std::size_t count = all.values.size() / 3, own = all.own_first / 3;
  std::vector<double> near(count, 0.0);
  for (std::size_t c = 0; c < count; ++c) {
    if (c >= own && c < own + which.size()) continue;  // already looked for here
    const double* a = all.values.data() + 3 * c;
    near[c] = cells.any_near(a[0], a[1], a[2], 2.0 * a[2], n) ? 1.0 : 0.0;
  }
  ranks.max(near);
  for (std::size_t k = 0; k < which.size(); ++k)
    if (near[own + k] > 0.0) flying[which[k]] = 0;
  return flying;
}

}  // namespace

double ring_thickness(const RegimeGeometry& g) {
  return g.radius * (1.0 - std::sqrt(std::max(0.0, 1.0 - std::clamp(g.fill_fraction, 0.0, 1.0))));
}

RegimeIndicators regime_indicators(const ParticleFrame& frame, const RegimeGeometry& g,
                                   const RankReduction& ranks) {
  RegimeIndicators ind;
  const std::size_t n = frame.size();
  double e_max = 0.0;
  for (double e : frame.extents) e_max = std::max(e_max, e);
  e_max = ranks.max(e_max);
  ind.largest_extent = e_max;
  ind.band_width = std::max(2.0 * ring_thickness(g), 4.0 * e_max);
  ind.airborne = free_flight(frame, g.radius, e_max, ranks);
  // Sectors at least two largest diameters long at the wall, so that a ring one grain thick
  // puts a centre in every one.
  const int sectors = std::clamp(
      static_cast<int>(2.0 * std::numbers::pi * g.radius / std::max(4.0 * e_max, 1e-12)), 4, 36);
  // Per sector whether it holds band material; last, whether a process lacks the velocities.
  std::vector<double> flags(static_cast<std::size_t>(sectors) + 1, 0.0);
  const Field* vel = frame.find("velocity");
  const auto stride = vel != nullptr ? static_cast<std::size_t>(vel->components) : 0;
  const bool has_v = vel != nullptr && stride >= 2 && vel->values.size() >= stride * n;
  const double w_om = g.angular_velocity;
  enum { total, band, above, flying, lz, i_body, rel, wall_vt, wall_body, particles, kinds };
  double sum[kinds] = {};
  for (std::size_t i = 0; i < n; ++i) {
    const double x = frame.positions[i][0], y = frame.positions[i][1], e = frame.extents[i];
    const double w = std::pow(e, frame.dimension);
    const double r = std::hypot(x, y);
    sum[total] += w;
    if (g.radius - (r + e) <= ind.band_width) {
      sum[band] += w;
      const double a = std::atan2(y, x) + std::numbers::pi;  // [0, 2π]
      flags[std::min(sectors - 1, static_cast<int>(a / (2.0 * std::numbers::pi) * sectors))] = 1;
    }
    if (y > 0.0) sum[above] += w;
    if (ind.airborne[i]) sum[flying] += w;
    if (has_v) {
      const double vx = vel->values[i * stride], vy = vel->values[i * stride + 1];
      sum[lz] += w * (x * vy - y * vx);
      sum[i_body] += w * r * r;
      // The drum's body rotation at this point is ω ẑ × r = ω (−y, x).
      sum[rel] += w * std::hypot(vx + w_om * y, vy - w_om * x);
      if (g.radius - (r + e) <= 0.5 * e && r > 0.0) {
        sum[wall_vt] += w * (x * vy - y * vx) / r;
        sum[wall_body] += w * w_om * r;
      }
    }
  }
  sum[particles] = static_cast<double>(n);
  flags.back() = has_v ? 0.0 : 1.0;
  ranks.sum(sum);
  ranks.max(flags);
  if (sum[particles] == 0.0) return ind;
  const bool all_v = flags.back() == 0.0;
  int cov = 0;
  for (int k = 0; k < sectors; ++k) cov += flags[static_cast<std::size_t>(k)] > 0.0 ? 1 : 0;
  ind.wall_coverage = static_cast<double>(cov) / sectors;
  ind.wall_band_fraction = sum[band] / sum[total];
  ind.above_centre_fraction = sum[above] / sum[total];
  ind.airborne_fraction = sum[flying] / sum[total];
  ind.corotation = all_v && w_om != 0.0 && sum[i_body] > 0.0 ? sum[lz] / (w_om * sum[i_body]) : nan;
  ind.relative_speed = all_v ? sum[rel] / sum[total] : nan;
  ind.wall_slip = sum[wall_body] != 0.0 ? 1.0 - sum[wall_vt] / sum[wall_body] : nan;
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

#include "granflow/analysis/drum_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "granflow/analysis/surface_bins.hpp"

namespace granflow {

Profile drum_surface(const ParticleFrame& frame, double bin_width, double radius) {
  const SurfaceBins bins = surface_bins(frame, bin_width, -radius, radius);
  Profile p;
  for (std::size_t i = 0; i < bins.size(); ++i) {
    if (bins.count[i] == 0) continue;
    p.x.push_back(bins.centre(i));
    p.y.push_back(bins.top[i]);
  }
  return p;
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  f.slope = f.intercept = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return f;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0)) return f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  f.points = static_cast<int>(n);
  return f;
}

LineFit fit_surface_middle(const Profile& surface, double fit_fraction) {
  if (surface.x.empty()) return fit_line({}, {});
  const double lo = surface.x.front(), hi = surface.x.back();
  const double margin = 0.5 * (1.0 - std::clamp(fit_fraction, 0.0, 1.0)) * (hi - lo);
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < surface.x.size(); ++i) {
    if (surface.x[i] < lo + margin || surface.x[i] > hi - margin) continue;
    xs.push_back(surface.x[i]);
    ys.push_back(surface.y[i]);
  }
  return fit_line(xs, ys);
}

double dynamic_angle_deg(const Profile& surface, double angular_velocity, double fit_fraction) {
  const LineFit f = fit_surface_middle(surface, fit_fraction);
  if (f.points < 2) return std::numeric_limits<double>::quiet_NaN();
  // docs/measures.md: positive when the surface rises toward the side the wall carries up.
  const double sign = angular_velocity < 0.0 ? -1.0 : 1.0;
  return sign * std::atan(f.slope) * 180.0 / std::numbers::pi;
}

double drum_area(const Profile& surface, double radius, double bin_width) {
  // PHYSICS.md §4 Volume per unit depth, between the drum's bottom and the free surface.
  double a = 0.0;
  for (std::size_t i = 0; i < surface.x.size(); ++i) {
    const double x = surface.x[i];
    const double bottom = -std::sqrt(std::max(0.0, radius * radius - x * x));
    a += std::max(0.0, surface.y[i] - bottom) * bin_width;
  }
  return a;
}

std::optional<double> equilibrium_time(const std::vector<double>& t, const std::vector<double>& v,
                                       double window, double tolerance) {
  const std::size_t n = std::min(t.size(), v.size());
  if (n == 0) return std::nullopt;
  const double t_last = t[n - 1];
  for (std::size_t k = 0; k < n; ++k) {
    if (t[k] + window > t_last) break;  // the window must be fully observed
    double sum = 0.0;
    std::size_t m = 0;
    for (std::size_t j = k; j < n && t[j] <= t[k] + window; ++j, ++m) sum += v[j];
    if (m < 3) continue;
    const double mean = sum / static_cast<double>(m);
    bool steady = std::isfinite(mean);
    for (std::size_t j = k; steady && j < k + m; ++j) steady = std::abs(v[j] - mean) <= tolerance;
    if (!steady) continue;
    double rest = 0.0;
    for (std::size_t j = k; j < n; ++j) rest += v[j];
    rest /= static_cast<double>(n - k);
    if (std::abs(rest - mean) <= tolerance) return t[k];
  }
  return std::nullopt;
}

}  // namespace granflow

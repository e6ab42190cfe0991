#include "granflow/analysis/drum_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "granflow/analysis/surface_bins.hpp"

namespace granflow {

Profile drum_surface(const ParticleFrame& frame, double bin_width, double radius,
                     const RankReduction& ranks) {
  const SurfaceBins bins = surface_bins(frame, bin_width, -radius, radius, ranks);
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
  struct Window {
    double mean = 0.0, var = 0.0;
    std::size_t count = 0;
  };
  // The window starting at each frame, if fully observed.
  std::vector<std::optional<Window>> windows(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (t[k] + window > t_last) break;
    Window w;
    for (std::size_t j = k; j < n && t[j] <= t[k] + window; ++j, ++w.count) w.mean += v[j];
    w.mean /= static_cast<double>(w.count);
    for (std::size_t j = k; j < k + w.count; ++j) w.var += (v[j] - w.mean) * (v[j] - w.mean);
    w.var /= static_cast<double>(std::max<std::size_t>(1, w.count - 1));
    if (w.count >= 3 && std::isfinite(w.mean)) windows[k] = w;
  }
  // The noise level of the steady state: the median within-window variance over the windows
  // in the second half of the run (a run that is to show equilibrium ends in it).
  std::vector<double> tail;
  for (std::size_t j = 0; j < n; ++j)
    if (windows[j] && t[j] >= 0.5 * (t[0] + t_last)) tail.push_back(windows[j]->var);
  if (tail.empty()) return std::nullopt;
  std::nth_element(tail.begin(), tail.begin() + tail.size() / 2, tail.end());
  const double noise = tail[tail.size() / 2];
  for (std::size_t k = 0; k < n; ++k) {
    if (t[k] + 2.0 * window > t_last) break;  // at least two windows of data after t_k
    if (!windows[k]) continue;
    double rest = 0.0;
    for (std::size_t j = k; j < n; ++j) rest += v[j];
    rest /= static_cast<double>(n - k);
    bool steady = std::isfinite(rest);
    for (std::size_t j = k; steady && j < n; ++j) {
      if (!windows[j]) continue;
      const auto& w = *windows[j];
      // Window means of a stationary signal scatter by σ/√n: that is not drift. A window whose
      // own spread is well above the steady noise (an oscillation the mean would average
      // away) is not steady either.
      const double allowed = tolerance + 2.0 * std::sqrt(noise / static_cast<double>(w.count));
      steady = std::abs(w.mean - rest) <= allowed && w.var <= 3.0 * noise + tolerance * tolerance;
    }
    if (steady) return t[k];
  }
  return std::nullopt;
}

}  // namespace granflow

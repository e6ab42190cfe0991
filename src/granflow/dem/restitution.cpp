#include "granflow/dem/restitution.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granflow::dem {

double beta_liggghts(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

// Dimensionless Hertz impact: δ = δ0 x, t = (δ0/v) τ with K δ0^{5/2} = m v², K = 4/3 E*√R*.
// Then k_n δ = m v²/δ0 x^{3/2} and the damping γ_n v_n becomes √5 |β| x^{1/4} x'
// (2√(5/6)·√(3/2) = √5, since S_n = 3/2 k_n). The rebound ends when the force reaches zero.
double hertz_restitution_of_beta(double beta) {
  const double c = std::sqrt(5.0) * std::abs(beta);
  auto acc = [c](double x, double u) {
    const double xp = std::max(x, 0.0);
    const double q = std::sqrt(std::sqrt(xp));        // x^{1/4}
    const double f = xp * std::sqrt(xp) + c * q * u;  // repulsive force (clamped below)
    return f > 0.0 ? -f : 0.0;
  };
  const double h = 2.0e-4;
  double x = 0.0, u = 1.0;
  for (int it = 0; it < 10000000; ++it) {
    const double k1x = u, k1u = acc(x, u);
    const double k2x = u + 0.5 * h * k1u, k2u = acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
    const double k3x = u + 0.5 * h * k2u, k3u = acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
    const double k4x = u + h * k3u, k4u = acc(x + h * k3x, u + h * k3u);
    x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    u += h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
    if (u < 0.0) {
      const double xp = std::max(x, 0.0);
      const double f = xp * std::sqrt(xp) + c * std::sqrt(std::sqrt(xp)) * u;
      if (f <= 0.0 || x <= 0.0) return -u;
    }
  }
  return -u;
}

double beta_hertz_exact(double e) {
  if (e >= 1.0) return 0.0;
  if (e <= 0.0) throw std::invalid_argument("restitution must be > 0");
  double lo = 0.0, hi = 1.0;  // |β|
  while (hertz_restitution_of_beta(-hi) > e) hi *= 2.0;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (hertz_restitution_of_beta(-mid) > e ? lo : hi) = mid;
    if (hi - lo < 1e-7) break;
  }
  return -0.5 * (lo + hi);
}

double beta_from_restitution(double e, const std::string& mapping) {
  if (mapping == "liggghts") return beta_liggghts(e);
  if (mapping == "exact") return beta_hertz_exact(e);
  throw std::invalid_argument("unknown damping mapping '" + mapping + "'");
}

}  // namespace granflow::dem

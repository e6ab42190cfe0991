#pragma once
// Wendland C2 smoothing kernel with support 2h (PHYSICS.md §2 Kernel).
#include <numbers>

namespace granflow::sph {

/// W(q) = α_d (1 − q/2)^4 (2q + 1), q = r/h ≤ 2; α_d = 7/(4πh²) in 2D, 21/(16πh³) in 3D.
template <int D>
struct WendlandC2 {
  static_assert(D == 2 || D == 3);
  double h = 1.0;
  double inv_h = 1.0;
  double alpha = 0.0;          // α_d
  double support = 2.0;        // 2h
  double gradient_coef = 0.0;  // −5 α_d / h²

  WendlandC2() = default;
  explicit WendlandC2(double smoothing_length)
      : h(smoothing_length), inv_h(1.0 / smoothing_length), support(2.0 * smoothing_length) {
    const double pi = std::numbers::pi;
    alpha = D == 2 ? 7.0 / (4.0 * pi * h * h) : 21.0 / (16.0 * pi * h * h * h);
    gradient_coef = -5.0 * alpha * inv_h * inv_h;
  }

  /// q = r/h and a = 1 − q/2 at a distance r inside the support: the terms that value and
  /// gradient_factor of a pair share (the pair loops take one square root per pair).
  struct Point {
    double q, a;
  };
  Point at(double r) const {
    const double q = r * inv_h;
    return {q, 1.0 - 0.5 * q};
  }
  /// W at a point inside the support, α_d a⁴ (2q + 1) (the pair loops' operation order).
  double value(const Point& p) const { return alpha * p.a * p.a * p.a * p.a * (2.0 * p.q + 1.0); }
  /// (∂W/∂r)/r at a point inside the support, −5 α_d a³/h².
  double gradient_factor(const Point& p) const { return gradient_coef * p.a * p.a * p.a; }

  /// W(r); zero for r ≥ 2h.
  double value(double r) const {
    const double q = r * inv_h;
    if (q >= 2.0) return 0.0;
    const double a = 1.0 - 0.5 * q;
    const double a2 = a * a;
    return alpha * a2 * a2 * (2.0 * q + 1.0);
  }
  /// ∂W/∂r = −5 α_d q (1 − q/2)³ / h; zero for r ≥ 2h.
  double derivative(double r) const {
    const double q = r * inv_h;
    if (q >= 2.0) return 0.0;
    const double a = 1.0 - 0.5 * q;
    return -5.0 * alpha * q * a * a * a * inv_h;
  }
  /// (∂W/∂r)/r = −5 α_d (1 − q/2)³ / h², so that ∇_i W_ij = x_ij · gradient_factor(r) without
  /// dividing by r (finite at r = 0).
  double gradient_factor(double r) const {
    const Point p = at(r);
    return p.q >= 2.0 ? 0.0 : gradient_factor(p);
  }
};

}  // namespace granflow::sph

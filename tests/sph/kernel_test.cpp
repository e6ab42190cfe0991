// Wendland C2 kernel (PHYSICS.md §2 Kernel): normalisation, support 2h, gradient consistency.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/sph/wendland_kernel.hpp"

using granflow::sph::WendlandC2;

namespace {
// Simpson integral of W over the plane (2D) or space (3D).
template <int D>
double kernel_integral(const WendlandC2<D>& k) {
  const int n = 20000;
  const double b = k.support, dr = b / n;
  double s = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double r = i * dr;
    const double shell = D == 2 ? 2.0 * std::numbers::pi * r : 4.0 * std::numbers::pi * r * r;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    s += w * shell * k.value(r);
  }
  return s * dr / 3.0;
}
}  // namespace

TEST(SphKernel, IntegratesToOne) {
  // Tolerance 1e-9: Simpson with 20000 intervals of a C2 polynomial.
  for (double h : {0.001, 0.0047, 0.3}) {
    EXPECT_NEAR(kernel_integral(WendlandC2<2>(h)), 1.0, 1e-9);
    EXPECT_NEAR(kernel_integral(WendlandC2<3>(h)), 1.0, 1e-9);
  }
}

TEST(SphKernel, SupportIsTwoH) {
  const WendlandC2<2> k(0.01);
  EXPECT_DOUBLE_EQ(k.support, 0.02);
  EXPECT_GT(k.value(0.0199), 0.0);
  EXPECT_EQ(k.value(0.02), 0.0);
  EXPECT_EQ(k.value(0.05), 0.0);
  EXPECT_EQ(k.derivative(0.02), 0.0);
  EXPECT_LT(k.derivative(0.0199), 0.0);
  // W and W' vanish smoothly at 2h (C2): W(2h − δ) = O(δ⁴).
  EXPECT_LT(k.value(0.02 - 1e-5) / k.value(0.0), 1e-10);
}

TEST(SphKernel, DerivativeMatchesFiniteDifference) {
  // Tolerance 1e-6 relative: central difference with step 1e-7 h.
  const WendlandC2<2> k(0.01);
  for (double r : {0.001, 0.005, 0.01, 0.015, 0.019}) {
    const double e = 1e-9;
    const double fd = (k.value(r + e) - k.value(r - e)) / (2 * e);
    EXPECT_NEAR(k.derivative(r), fd, 1e-6 * std::abs(fd));
    EXPECT_NEAR(k.gradient_factor(r) * r, k.derivative(r), 1e-12 * std::abs(fd));
  }
}

namespace {
struct LatticeSums {
  double shepard = 0.0;               // Σ V W_ij
  double b[2][2] = {{0, 0}, {0, 0}};  // Σ V (x_j − x_i) ⊗ ∇_i W_ij
};
LatticeSums lattice_sums(double ratio, double dx) {
  const WendlandC2<2> k(ratio * dx);
  LatticeSums s;
  const double vol = dx * dx;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j) {
      const double xji[2] = {i * dx, j * dx};  // x_j − x_i
      const double r = std::hypot(xji[0], xji[1]);
      s.shepard += vol * k.value(r);
      const double f = k.gradient_factor(r);
      const double g[2] = {-xji[0] * f, -xji[1] * f};  // ∇_i W_ij = x_ij F
      for (int a = 0; a < 2; ++a)
        for (int c = 0; c < 2; ++c) s.b[a][c] += vol * xji[a] * g[c];
    }
  return s;
}
}  // namespace

TEST(SphKernel, LatticeSumIsNearOne) {
  // Σ V W on a square lattice at h = 1.2 Δx: 1.018 (the known lattice error of Wendland C2;
  // independent Python check 1.01795). Tolerance 2 %; 0.6 % at h = 1.5 Δx.
  EXPECT_NEAR(lattice_sums(1.2, 0.004).shepard, 1.0, 0.02);
  EXPECT_NEAR(lattice_sums(1.5, 0.004).shepard, 1.0, 0.006);
}

TEST(SphKernel, GradientOfLinearField) {
  // The difference form Σ V (f_j − f_i) ∇_i W_ij of f = a·x equals B a with
  // B = Σ V (x_j − x_i) ⊗ ∇W. B is exactly symmetric and diagonal on the lattice (the estimate
  // is exact in direction, round-off 1e-12), its diagonal is 0.964 at h = 1.2 Δx (3.6 % low,
  // tolerance 4 %) and 0.997 at h = 1.5 Δx (tolerance 0.5 %) (independent Python lattice sums:
  // 0.96385 and 0.99740). The constant field's gradient is zero by construction (f_j − f_i).
  for (double ratio : {1.2, 1.5}) {
    const LatticeSums s = lattice_sums(ratio, 0.004);
    EXPECT_NEAR(s.b[0][1], 0.0, 1e-12);
    EXPECT_NEAR(s.b[1][0], 0.0, 1e-12);
    EXPECT_NEAR(s.b[0][0], s.b[1][1], 1e-12);
    EXPECT_NEAR(s.b[0][0], 1.0, ratio == 1.2 ? 0.04 : 0.005);
  }
}

TEST(SphKernel, PairPointAgreesWithTheDistanceForm) {
  // The pair loops' W and (∂W/∂r)/r from at(r) equal value(r) and gradient_factor(r) to
  // round-off (1e-14 relative: another operation order).
  const WendlandC2<2> k(0.0047);
  for (double r : {0.0, 0.0005, 0.003, 0.0047, 0.007, 0.0093}) {
    const auto p = k.at(r);
    EXPECT_DOUBLE_EQ(p.q, r / k.h);
    EXPECT_NEAR(k.value(p), k.value(r), 1e-14 * k.value(0.0));
    EXPECT_NEAR(k.gradient_factor(p), k.gradient_factor(r),
                1e-14 * std::abs(k.gradient_factor(0.0)));
  }
}

// The SPH pair terms (PHYSICS.md §2) against hand computations, finite differences and their
// symmetries: continuity, velocity gradient, stress term, Monaghan viscosity, artificial stress.
#include "granflow/sph/pair_terms.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "granflow/sph/artificial_stress.hpp"
#include "granflow/sph/artificial_viscosity.hpp"
#include "granflow/sph/wendland_kernel.hpp"

using namespace granflow;
using namespace granflow::sph;

namespace {
// ∇_i W_ij = x_ij (∂W/∂r)/r.
Vec2 kernel_gradient(const WendlandC2<2>& k, const Vec2& x_ij) {
  const double f = k.gradient_factor(std::hypot(x_ij[0], x_ij[1]));
  return {{x_ij[0] * f, x_ij[1] * f}};
}

// A disordered cloud: a lattice of spacing dx, each point moved by up to 0.2 dx.
std::vector<Vec2> cloud(int n, double dx) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2 * dx, 0.2 * dx);
  std::vector<Vec2> x;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) x.push_back({{i * dx + jitter(rng), j * dx + jitter(rng)}});
  return x;
}
}  // namespace

TEST(SphPairTerms, ContinuityIsTheRateOfTheKernel) {
  // m v_ij·∇_i W_ij = m dW(|x_ij|)/dt: central difference of W along the relative motion,
  // tolerance 1e-7 relative (step 1e-6 of the pair's time scale).
  const WendlandC2<2> k(0.01);
  const double m = 0.03;
  const Vec2 x_ij{{0.006, -0.0045}}, v_ij{{-0.3, 0.2}};
  const double dt = 1e-8;
  const auto w_at = [&](double t) {
    return k.value(std::hypot(x_ij[0] + t * v_ij[0], x_ij[1] + t * v_ij[1]));
  };
  const double fd = m * (w_at(dt) - w_at(-dt)) / (2.0 * dt);
  const double term = continuity_term(m, v_ij, kernel_gradient(k, x_ij));
  EXPECT_NEAR(term, fd, 1e-7 * std::abs(fd));
  EXPECT_GT(term, 0.0);  // approaching: compression
  // The same for j (v_ji·∇_j W_ji): exactly, every factor changes sign.
  const Vec2 g = kernel_gradient(k, x_ij);
  EXPECT_EQ(continuity_term(m, -v_ij, -g), term);
  // Hand value: m (v_x g_x + v_y g_y).
  EXPECT_DOUBLE_EQ(term, m * (v_ij[0] * g[0] + v_ij[1] * g[1]));
}

TEST(SphPairTerms, RenormalisedVelocityGradientIsExactForALinearField) {
  // v = A x on a disordered cloud: L̃ = Σ V_j (v_j − v_i) ⊗ ∇W and B = Σ V_j (x_j − x_i) ⊗ ∇W
  // give L̃ B⁻¹ = A exactly (to round-off, 1e-10 relative) at an interior particle; the raw L̃
  // is A × B, about 0.96 A at h = 1.2 Δx.
  const double dx = 0.004, vol = dx * dx;
  const WendlandC2<2> k(1.2 * dx);
  const std::vector<Vec2> x = cloud(9, dx);
  const VelocityGradient a{0.7, -1.3, 2.1, 0.4};
  const auto v = [&](const Vec2& p) {
    return Vec2{{a.xx * p[0] + a.xy * p[1], a.yx * p[0] + a.yy * p[1]}};
  };
  const std::size_t i = 4 * 9 + 4;  // the centre
  VelocityGradient l, b;
  for (std::size_t j = 0; j < x.size(); ++j) {
    if (j == i) continue;
    const Vec2 x_ij = x[i] - x[j];
    const Vec2 g = kernel_gradient(k, x_ij);
    const Vec2 vg{{vol * g[0], vol * g[1]}};
    const VelocityGradient dl = velocity_gradient_term(v(x[i]) - v(x[j]), vg);
    const VelocityGradient db = velocity_gradient_term(x_ij, vg);
    l = {l.xx + dl.xx, l.xy + dl.xy, l.yx + dl.yx, l.yy + dl.yy};
    b = {b.xx + db.xx, b.xy + db.xy, b.yx + db.yx, b.yy + db.yy};
  }
  EXPECT_NEAR(b.xx, 0.96, 0.05);  // the lattice's kernel-gradient consistency
  EXPECT_NEAR(b.yy, 0.96, 0.05);
  const double det = b.xx * b.yy - b.xy * b.yx;
  const VelocityGradient c{b.yy / det, -b.xy / det, -b.yx / det, b.xx / det};
  const VelocityGradient lc{l.xx * c.xx + l.xy * c.yx, l.xx * c.xy + l.xy * c.yy,
                            l.yx * c.xx + l.yy * c.yx, l.yx * c.xy + l.yy * c.yy};
  EXPECT_NEAR(lc.xx, a.xx, 1e-10);
  EXPECT_NEAR(lc.xy, a.xy, 1e-10);
  EXPECT_NEAR(lc.yx, a.yx, 1e-10);
  EXPECT_NEAR(lc.yy, a.yy, 1e-10);
}

TEST(SphPairTerms, VelocityGradientTermByHand) {
  // −v_ij ⊗ V_j ∇_i W_ij; the j side (v_ji ⊗ ∇_j W_ji) is the same with V_i: exactly.
  const Vec2 v_ij{{0.5, -2.0}}, vg{{3.0, 0.25}};
  const VelocityGradient t = velocity_gradient_term(v_ij, vg);
  EXPECT_EQ(t.xx, -1.5);
  EXPECT_EQ(t.xy, -0.125);
  EXPECT_EQ(t.yx, 6.0);
  EXPECT_EQ(t.yy, 0.5);
  const VelocityGradient u = velocity_gradient_term(-v_ij, -vg);
  EXPECT_EQ(u.xx, t.xx);
  EXPECT_EQ(u.yy, t.yy);
}

TEST(SphPairTerms, StressTermIsAntisymmetricAndConservesMomentum) {
  // Swapping i and j (∇_j W_ji = −∇_i W_ij) negates the pair force exactly.
  const VelocityGradient mi{-3.0, 0.5, 0.5, -2.0}, mj{-1.0, -0.25, 0.75, -4.0};
  const Vec2 g{{0.3, -0.7}};
  const double visc = 0.2;
  const Vec2 fij = stress_term(mi, mj, visc, g), fji = stress_term(mj, mi, visc, -g);
  EXPECT_EQ(fij[0], -fji[0]);
  EXPECT_EQ(fij[1], -fji[1]);
  // Hand value, an isotropic pressure p: M = −p/ρ² I, so f = (−2p/ρ² − Π) g.
  const double p = 1000.0, rho = 2000.0, m = -p / (rho * rho);
  const Vec2 f = stress_term({m, 0.0, 0.0, m}, {m, 0.0, 0.0, m}, visc, g);
  EXPECT_DOUBLE_EQ(f[0], (2.0 * m - visc) * g[0]);
  EXPECT_DOUBLE_EQ(f[1], (2.0 * m - visc) * g[1]);
  // A random stress field on a cloud: the pair forces sum to zero (1e-12 of their magnitude).
  const double dx = 0.004;
  const WendlandC2<2> k(1.2 * dx);
  const std::vector<Vec2> x = cloud(6, dx);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> s(-1.0, 1.0);
  std::vector<VelocityGradient> ms(x.size());
  for (auto& e : ms) e = {s(rng), s(rng), s(rng), s(rng)};
  Vec2 total{}, scale{};
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const Vec2 gij = kernel_gradient(k, x[i] - x[j]);
      const Vec2 fi = stress_term(ms[i], ms[j], 0.1, gij);
      const Vec2 fj = stress_term(ms[j], ms[i], 0.1, -gij);
      total += fi + fj;
      scale += Vec2{{std::abs(fi[0]), std::abs(fi[1])}};
    }
  EXPECT_LE(std::abs(total[0]), 1e-12 * scale[0]);
  EXPECT_LE(std::abs(total[1]), 1e-12 * scale[1]);
}

TEST(SphPairTerms, MonaghanViscosity) {
  const double h = 0.005, c = 53.0, rho_i = 2000.0, rho_j = 2100.0;
  const MonaghanViscosity p(h, 0.1, 0.5, c);
  const double r2 = 0.004 * 0.004;
  // Separating or sliding past each other: no viscosity.
  EXPECT_EQ(monaghan_viscosity(p, 0.3 * 0.004, r2, rho_i, rho_j), 0.0);
  EXPECT_EQ(monaghan_viscosity(p, 0.0, r2, rho_i, rho_j), 0.0);
  // Approaching, v_ij·x_ij = −1 m/s × 4 mm: by hand.
  const double vr = -0.004;
  const double phi = h * vr / (r2 + 0.01 * h * h);
  const double expected = (-0.1 * c * phi + 0.5 * phi * phi) / (0.5 * (rho_i + rho_j));
  const double pi = monaghan_viscosity(p, vr, r2, rho_i, rho_j);
  EXPECT_DOUBLE_EQ(pi, expected);
  EXPECT_GT(pi, 0.0);  // a positive Π: repulsive in the momentum term (−Π I)
  // Symmetric in i, j (v_ji·x_ji = v_ij·x_ij).
  EXPECT_EQ(monaghan_viscosity(p, vr, r2, rho_j, rho_i), pi);
}

TEST(SphPairTerms, ArtificialStressPairTerm) {
  const double dx = 0.004;
  const WendlandC2<2> k(1.2 * dx);
  const double inv_wdx = 1.0 / k.value(dx);
  // f_ij = W(r)/W(Δx): 1 at the particle spacing, smaller beyond, 0 at the support.
  EXPECT_DOUBLE_EQ(artificial_stress_factor(k.value(dx), inv_wdx, 2.55), 1.0);
  EXPECT_NEAR(artificial_stress_factor(k.value(1.5 * dx), inv_wdx, 2.55),
              std::pow(k.value(1.5 * dx) / k.value(dx), 2.55), 1e-15);
  EXPECT_EQ(artificial_stress_factor(k.value(k.support), inv_wdx, 2.55), 0.0);
  // f (R_i + R_j)·g by hand, and antisymmetric.
  const ArtificialStress ri{-2.0, -1.0, 0.5}, rj{-1.0, 0.0, -0.25};
  const Vec2 g{{0.5, 2.0}};
  const Vec2 t = artificial_stress_term(0.5, ri, rj, g);
  EXPECT_DOUBLE_EQ(t[0], 0.5 * (-3.0 * 0.5 + 0.25 * 2.0));
  EXPECT_DOUBLE_EQ(t[1], 0.5 * (0.25 * 0.5 - 1.0 * 2.0));
  const Vec2 u = artificial_stress_term(0.5, rj, ri, -g);
  EXPECT_EQ(u[0], -t[0]);
  EXPECT_EQ(u[1], -t[1]);
}

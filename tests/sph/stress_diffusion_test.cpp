// Stress diffusion (docs/sph.md Stress diffusion): dσ_i/dt = 2 ζ h c Σ_j V_j (σ_i − σ_j − σ^g_ij)
// (∂W/∂r)/r over the material neighbours, the SPH Laplacian of σ less its geostatic part.
// - a quadratic field diffuses at ζ h c ∇²σ inside the material;
// - a geostatic field (σ_yy = −ρ0 g (H − y), σ_xx = σ_zz = K0 σ_yy) is left unchanged, free
//   surfaces and corners included;
// - the pair form conserves Σ V σ and damps particle-to-particle noise.
// Every particle is clamped (v = 0, so L = 0 and ρ stays): the stress changes by the diffusion
// alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "granflow/core/error.hpp"
#include "granflow/sph/sph_solver.hpp"

using namespace granflow;
using namespace granflow::sph;

namespace {
constexpr double kDx = 0.01;
constexpr int kSide = 20;
constexpr double kZeta = 0.1;
constexpr double kRho = 2000.0;

// A square lattice patch without walls, every particle clamped, stress from `field`.
template <class Field>
SphScene clamped_patch(Field&& field) {
  SphScene sc;
  sc.spacing_x = sc.spacing_y = kDx;
  for (int j = 0; j < kSide; ++j)
    for (int i = 0; i < kSide; ++i) {
      const Vec2 x{{(i + 0.5) * kDx, (j + 0.5) * kDx}};
      sc.position.push_back(x);
      sc.velocity.push_back({});
      sc.stress.push_back(field(x));
      sc.clamped.push_back(1);
    }
  return sc;
}

SphParams diffusion_params(double gravity, double k0) {
  SphParams p;
  p.density = kRho;
  p.youngs_modulus = 1e6;
  p.material = make_drucker_prager(1e6, 0.3, 30.0 * std::numbers::pi / 180, 0.0, 0.0, true);
  p.gravity = {{0.0, -gravity}};
  p.viscosity_alpha = 0.0;
  p.artificial_stress = 0.0;
  p.stress_diffusion = kZeta;
  p.stress_diffusion_k0 = k0;
  p.threads = 1;
  return p;
}

double distance_to_edge(double x, double y) {
  const double side = kSide * kDx;
  return std::min({x, y, side - x, side - y});
}
}  // namespace

TEST(SphStressDiffusion, QuadraticFieldDiffusesAtTheAnalyticRate) {
  // σ = −(p0 + a r²) I (isotropic, inside the cone; elastic material): ∇²σ_xx = −4a.
  const double p0 = 1e4, a = 1e6, xc = 0.5 * kSide * kDx;
  SphSolver s(clamped_patch([&](const Vec2& x) {
                const double r2 = (x[0] - xc) * (x[0] - xc) + (x[1] - xc) * (x[1] - xc);
                const double v = -(p0 + a * r2);
                return PlaneStress{v, v, v, 0.0};
              }),
              diffusion_params(0.0, 0.5));
  const std::vector<double> before = s.state().sxx;
  s.step();
  const double dt = s.last_time_step();
  const double expected = kZeta * s.smoothing_length() * s.sound_speed() * (-4.0 * a);
  int inside = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double x = s.state().x[i], y = s.state().y[i];
    if (distance_to_edge(x, y) < 2.5 * s.smoothing_length()) continue;
    ++inside;
    const double rate = (s.state().sxx[i] - before[i]) / dt;
    // The lattice Laplacian of the Wendland C2 at h = 1.2Δx: within 5 % of the continuum's.
    EXPECT_NEAR(rate, expected, 0.05 * std::abs(expected)) << "particle at " << x << ", " << y;
    worst = std::max(worst, std::abs(rate / expected - 1.0));
    EXPECT_EQ(s.state().syy[i] - before[i], s.state().sxx[i] - before[i]);  // isotropic stays
  }
  EXPECT_GT(inside, 50);
  std::printf("largest relative error of the diffusion rate inside: %.3g\n", worst);
}

TEST(SphStressDiffusion, GeostaticFieldIsUnchangedAtFreeSurfacesToo) {
  const double g = 9.81, k0 = 0.43, height = kSide * kDx;
  SphSolver s(clamped_patch([&](const Vec2& x) {
                const double syy = -kRho * g * (height - x[1]);
                return PlaneStress{k0 * syy, syy, k0 * syy, 0.0};
              }),
              diffusion_params(g, k0));
  const std::vector<double> sxx = s.state().sxx, syy = s.state().syy;
  for (int k = 0; k < 20; ++k) s.step();
  const double scale = kRho * g * height;
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(s.state().syy[i], syy[i], 1e-12 * scale);
    EXPECT_NEAR(s.state().sxx[i], sxx[i], 1e-12 * scale);
    EXPECT_NEAR(s.state().sxy[i], 0.0, 1e-12 * scale);
  }
}

TEST(SphStressDiffusion, ConservesTheVolumeIntegralAndDampsNoise) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  const double p0 = 1e4;
  SphSolver s(clamped_patch([&](const Vec2&) {
                const double v = -p0 * (1.0 + 0.3 * noise(rng));
                return PlaneStress{v, v, v, 0.0};
              }),
              diffusion_params(0.0, 0.5));
  auto moments = [&](double& sum, double& var) {
    sum = var = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) sum += s.state().sxx[i];  // V equal and fixed
    const double mean = sum / static_cast<double>(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      var += (s.state().sxx[i] - mean) * (s.state().sxx[i] - mean);
  };
  double sum0, var0, sum1, var1;
  moments(sum0, var0);
  for (int k = 0; k < 25; ++k) s.step();  // about one diffusion time h/(2ζc)
  moments(sum1, var1);
  std::printf("variance after 25 steps: %.3g of the initial\n", var1 / var0);
  EXPECT_NEAR(sum1, sum0, 1e-12 * std::abs(sum0));
  EXPECT_LT(var1, 0.5 * var0);
}

TEST(SphStressDiffusion, RefusedWithTheTotalLagrangianFormulation) {
  SphParams p = diffusion_params(0.0, 0.5);
  p.total_lagrangian = true;
  EXPECT_THROW(SphSolver(clamped_patch([](const Vec2&) { return PlaneStress{}; }), p), InputError);
}

// Density at free surfaces (docs/sph.md Density).
// - Pair continuity integrates exactly to ρ_i(t) = ρ_i(0) + m Σ_j [W_ij(t) − W_ij(0)], since
//   d/dt W_ij = v_ij·∇_iW_ij: a particle that the flow brings from the interior to a free
//   surface loses the kernel sum of its missing neighbours, with no dilation of the material.
// - The Shepard filter ρ_i = Σ m W_ij / Σ (m/ρ_j) W_ij is exact for a uniform density, free
//   surfaces and corners included, and removes that loss.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "granflow/sph/sph_solver.hpp"

using namespace granflow;
using namespace granflow::sph;

namespace {
constexpr double kDx = 0.01;
constexpr int kSide = 12;
constexpr double kSpeed = 1.0;  // [m/s] of the upper half

// A square patch without walls or gravity whose upper half moves away from the lower one as a
// rigid body: each half keeps its density, and the rows on each side of the split become free
// surfaces.
SphScene split_patch() {
  SphScene sc;
  sc.spacing_x = sc.spacing_y = kDx;
  for (int j = 0; j < kSide; ++j)
    for (int i = 0; i < kSide; ++i) {
      sc.position.push_back({{(i + 0.5) * kDx, (j + 0.5) * kDx}});
      sc.velocity.push_back({{0.0, j >= kSide / 2 ? kSpeed : 0.0}});
      sc.stress.push_back({});
    }
  return sc;
}

// A nearly rigid-free material: E = 1 Pa, so the particles keep their velocities (ballistic
// motion) and only the kinematics act on the density.
SphParams ballistic_params(int filter_interval) {
  SphParams p;
  p.density = 2000.0;
  p.youngs_modulus = 1.0;
  p.material = make_drucker_prager(1.0, 0.3, 30.0 * std::numbers::pi / 180, 0.0, 0.0);
  p.gravity = {{0.0, 0.0}};
  p.viscosity_alpha = 0.0;
  p.artificial_stress = 0.0;
  p.fixed_time_step = 1e-4;
  p.density_filter_interval = filter_interval;
  p.threads = 1;
  return p;
}

// m Σ_j W_ij over the material, self included.
std::vector<double> kernel_sums(const SphSolver& s) {
  const auto& u = s.state();
  std::vector<double> sum(s.size(), 0.0);
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = 0; j < s.size(); ++j)
      sum[i] += s.particle_mass() * s.kernel().value(std::hypot(u.x[i] - u.x[j], u.y[i] - u.y[j]));
  return sum;
}

double max_deviation(const SphSolver& s) {
  double d = 0.0;
  for (double r : s.state().rho) d = std::max(d, std::abs(r / s.params().density - 1.0));
  return d;
}
}  // namespace

TEST(SphDensity, PairContinuityIsTheChangeOfTheKernelSum) {
  SphSolver s(split_patch(), ballistic_params(0));
  const std::vector<double> sum0 = kernel_sums(s);
  const std::vector<double> rho0 = s.state().rho;
  for (int k = 0; k < 500; ++k) s.step();  // 0.05 s: the halves are 5 Δx > 2h apart
  const std::vector<double> sum1 = kernel_sums(s);
  double worst = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    worst = std::max(worst, std::abs((s.state().rho[i] - rho0[i]) - (sum1[i] - sum0[i])));
  // The leapfrog's O(Δt²) error over 500 steps: 1e-4 of ρ0.
  EXPECT_LT(worst, 1e-4 * s.params().density);
  // Neither half is deformed, yet the pair continuity has lost the kernel sum across the
  // split, m Σ_{j in the other half} W_ij(0), at the new surfaces (≈ 19 % of ρ0).
  const auto& x0 = split_patch().position;
  double lost = 0.0;
  for (std::size_t i = 0; i < x0.size(); ++i) {
    double sum = 0.0;
    for (std::size_t j = 0; j < x0.size(); ++j)
      if ((i < x0.size() / 2) != (j < x0.size() / 2))
        sum += s.particle_mass() *
               s.kernel().value(std::hypot(x0[i][0] - x0[j][0], x0[i][1] - x0[j][1]));
    lost = std::max(lost, sum / s.params().density);
  }
  EXPECT_GT(lost, 0.1);
  EXPECT_NEAR(max_deviation(s), lost, 1e-4);
}

TEST(SphDensity, ShepardFilterKeepsTheDensityAtFreeSurfaces) {
  SphSolver plain(split_patch(), ballistic_params(0));
  SphSolver filtered(split_patch(), ballistic_params(20));
  for (int k = 0; k < 500; ++k) {
    plain.step();
    filtered.step();
  }
  double mean = 0.0;
  for (double r : plain.state().rho) mean += (1.0 - r / plain.params().density) / plain.size();
  std::printf(
      "[density] max |rho/rho0 - 1| after the split: pairs %.4f (mean %.4f), filtered %.4f\n",
      max_deviation(plain), mean, max_deviation(filtered));
  // The filter spreads the loss of the surface rows over the six rows of each half (their
  // mean loss is 3 %) and the passes leave a gradient towards the surface: under 30 % of the
  // unfiltered peak.
  EXPECT_LT(max_deviation(filtered), 0.3 * max_deviation(plain));
}

TEST(SphDensity, ShepardFilterIsExactForAUniformDensity) {
  SphScene sc = split_patch();
  for (auto& v : sc.velocity) v = {{0.0, 0.0}};
  SphParams p = ballistic_params(1);
  SphSolver s(sc, p);
  s.step();  // one pass of the filter on the uniform ρ0, corners and edges included
  EXPECT_LT(max_deviation(s), 1e-14);
}

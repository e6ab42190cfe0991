// A disk and a sphere on an incline (dem_incline_rolling_sliding_analytic.csv): rolling without
// slip below tan θ = 3μ (disk) / 3.5μ (sphere) with a = g sin θ/(1 + k), sliding above with
// a = g (sin θ − μ cos θ). And EPSD rolling resistance on a level plane.
#include <gtest/gtest.h>

#include "dem_test_util.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

namespace {

const Material kMat{1e8, 0.3, 2500};
constexpr double kR = 0.005, kG = 9.81;

/// Releases a particle resting on the floor y = 0 with gravity tilted by θ (the incline), lets it
/// settle onto the plane, then measures the mean acceleration along x over `span` seconds, and
/// the final slip speed |v − ω × (−R n)| of the contact point.
template <int D>
void incline(double theta, double mu, double& accel, double& slip, double span = 0.1) {
  ContactSettings c;
  c.friction = mu;
  c.beta = beta_from_restitution(0.5, "exact");
  auto sys = make_system<D>(kMat, c, 2e-6);
  sys.set_walls(floor_walls<D>());
  auto& s = sys.settings();
  s.gravity = v<D>(kG * std::sin(theta), -kG * std::cos(theta));
  // Start at the static overlap (Hertz, m g cos θ), at rest.
  double m, inertia;
  mass_and_inertia<D>(kR, kMat.density, 0.05, m, inertia);
  const double e_star = 1.0 / ((1 - 0.09) / kMat.youngs_modulus);
  const double delta =
      std::pow(m * kG * std::cos(theta) / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
  sys.add_particle(v<D>(0, kR - delta), kR, 0);
  const int warm = 2000, steps = static_cast<int>(span / 2e-6);
  for (int k = 0; k < warm; ++k) sys.step();
  const double v0 = sys.particles().v[0][0], t0 = sys.time();
  for (int k = 0; k < steps; ++k) sys.step();
  const auto& p = sys.particles();
  accel = (p.v[0][0] - v0) / (sys.time() - t0);
  double w;
  if constexpr (D == 2)
    w = p.w[0];
  else
    w = p.w[0][2];
  slip = p.v[0][0] + w * kR;  // contact point velocity: v + ω ẑ × (−R ŷ) = v + ωR
}

}  // namespace

// Rolling (tan θ = 0.8 × limit) and sliding (1.5 × limit): acceleration within 1 % of the
// analytic value; while rolling the contact point's slip speed stays below 1 % of v.
TEST(Incline, DiskAndSphereRollOrSlide) {
  const double mu = 0.2;
  for (int dim : {2, 3}) {
    const double k = dim == 2 ? 0.5 : 0.4;
    const double limit = mu * (1 + k) / k;  // 3μ, 3.5μ
    for (double factor : {0.8, 1.5}) {
      const double theta = std::atan(factor * limit);
      double a, slip;
      if (dim == 2)
        incline<2>(theta, mu, a, slip);
      else
        incline<3>(theta, mu, a, slip);
      const double expect = factor < 1 ? kG * std::sin(theta) / (1 + k)
                                       : kG * (std::sin(theta) - mu * std::cos(theta));
      EXPECT_NEAR(a / expect, 1.0, 0.01) << "D " << dim << " factor " << factor;
      const double speed = a * 0.1;
      if (factor < 1)
        EXPECT_LT(std::abs(slip), 0.01 * speed) << "rolling without slip, D " << dim;
      else
        EXPECT_GT(std::abs(slip), 0.1 * speed) << "sliding, D " << dim;
    }
  }
}

namespace {

/// A particle rolling on a level floor at v0 (ω = −v0/R), with rolling friction μ_r: distance
/// travelled until it stops (or after `max_time`).
template <int D>
double rolling_distance(double mu_r, double v0, double max_time, double& v_end) {
  ContactSettings c;
  c.friction = 0.5;
  c.rolling_friction = mu_r;
  c.rolling_damping = 0.3;
  c.beta = beta_from_restitution(0.5, "exact");
  auto sys = make_system<D>(kMat, c, 2e-6);
  sys.set_walls(floor_walls<D>());
  sys.settings().gravity = v<D>(0, -kG);
  double m, inertia;
  mass_and_inertia<D>(kR, kMat.density, 0.05, m, inertia);
  const double e_star = 1.0 / ((1 - 0.09) / kMat.youngs_modulus);
  const double delta = std::pow(m * kG / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
  Rot<D> w{};
  if constexpr (D == 2)
    w = -v0 / kR;
  else
    w = Vec3{{0, 0, -v0 / kR}};
  sys.add_particle(v<D>(0, kR - delta), kR, 0, v<D>(v0, 0), w);
  const auto steps = static_cast<long>(max_time / 2e-6);
  for (long k = 0; k < steps; ++k) {
    sys.step();
    if (k > 1000 && k % 100 == 0 && std::abs(sys.particles().v[0][0]) < 1e-4 * v0) break;
  }
  v_end = sys.particles().v[0][0];
  return sys.particles().x[0][0];
}

}  // namespace

// EPSD (PHYSICS.md §1): with the torque at its cap μ_r R F_n the rolling decelerates at
// a = μ_r g / (1 + k), so it stops after s = v1² (1 + k) / (2 μ_r g). v1 is the speed once the
// spring is fully mobilised: while it winds up through θ_w = M_max / k_r the damping torque
// C_r ω (on below the cap) takes the angular impulse C_r θ_w, and the spring k_r θ_w²/(2ω0) less
// than the cap would (2 % of the momentum for the disk here). Distance within 1.5 % of that;
// v1 = v0 would be 4.5 % long for the disk, 1 % for the sphere. With μ_r = 0 it keeps its speed
// (within 0.1 % after 0.3 s).
TEST(RollingResistance, EpsdStopDistance) {
  const double mu_r = 0.1, v0 = 0.1, eta = 0.3;
  for (int dim : {2, 3}) {
    const double k = dim == 2 ? 0.5 : 0.4;
    double m, inertia;
    if (dim == 2)
      mass_and_inertia<2>(kR, kMat.density, 0.05, m, inertia);
    else
      mass_and_inertia<3>(kR, kMat.density, 0.05, m, inertia);
    const double e_star = kMat.youngs_modulus / (1 - 0.09);
    const double fn = m * kG;
    const double delta = std::pow(fn / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
    const double kn = 4.0 / 3.0 * e_star * std::sqrt(kR * delta);
    const double kr = 2.25 * kn * mu_r * mu_r * kR * kR;
    const double i_r = inertia + m * kR * kR, w0 = v0 / kR;
    const double cap = mu_r * kR * fn, theta_w = cap / kr;
    const double lost = 2 * eta * std::sqrt(i_r * kr) * theta_w - cap * theta_w / (2 * w0);
    const double v1 = v0 * (1 - lost / (i_r * w0));
    const double expect = v1 * v1 * (1 + k) / (2 * mu_r * kG);
    double v_end;
    const double s = dim == 2 ? rolling_distance<2>(mu_r, v0, 0.5, v_end)
                              : rolling_distance<3>(mu_r, v0, 0.5, v_end);
    EXPECT_NEAR(s / expect, 1.0, 0.015) << "D " << dim << " s " << s << " expect " << expect;
    EXPECT_LT(std::abs(v_end), 1e-3 * v0) << "stopped, D " << dim;
    const double s0 = dim == 2 ? rolling_distance<2>(0.0, v0, 0.3, v_end)
                               : rolling_distance<3>(0.0, v0, 0.3, v_end);
    EXPECT_NEAR(v_end / v0, 1.0, 1e-3) << "mu_r = 0 rolls on, D " << dim;
    EXPECT_GT(s0, 0.9 * v0 * 0.3);
  }
}

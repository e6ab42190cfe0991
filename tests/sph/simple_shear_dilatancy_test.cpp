// Dilatancy in simple shear under constant normal stress (PHYSICS.md §2 Constitutive model):
// ψ > 0 dilates the sample, ψ = 0 does not. Strain-driven integration of the constitutive
// update alone: v_x = γ̇ y with ε̇_xx = ε̇_zz = 0 and ε̇_yy chosen each step so that σ̇_yy = 0.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/sph/drucker_prager.hpp"

using namespace granflow::sph;

namespace {
struct ShearResult {
  double volumetric_strain_rate_ratio;  // Δε_v / Δγ over the last part of the test
  double volumetric_strain;             // ε_v at the end (expansion > 0)
};

ShearResult shear(double psi_deg, DilatancyPotential pot = DilatancyPotential::paper) {
  const double deg = std::numbers::pi / 180.0;
  const DruckerPrager m =
      make_drucker_prager(5.84e6, 0.3, 21.9 * deg, psi_deg * deg, 0.0, false, pot);
  PlaneStress s{-6500.0, -10000.0, -6500.0, 0.0};  // K0 = 0.65: inside the surface
  const double gdot = 1.0, dt = 2e-6, total = 0.06;
  double ev = 0.0, ev_mark = 0.0;
  const int steps = static_cast<int>(total / dt);
  for (int n = 0; n < steps; ++n) {
    // σ̇_yy is affine in ε̇_yy on each branch: solve for σ̇_yy = 0 with two evaluations.
    const double r0 = stress_rate(m, s, {0.0, gdot, 0.0, 0.0}).rate.yy;
    const double r1 = stress_rate(m, s, {0.0, gdot, 0.0, 1e-3}).rate.yy;
    const double eyy = -r0 * 1e-3 / (r1 - r0);
    const StressRateResult r = stress_rate(m, s, {0.0, gdot, 0.0, eyy});
    s = {s.xx + dt * r.rate.xx, s.yy + dt * r.rate.yy, s.zz + dt * r.rate.zz,
         s.xy + dt * r.rate.xy};
    return_to_yield(m, s);
    ev += eyy * dt;
    if (n == steps / 2) ev_mark = ev;
  }
  return {(ev - ev_mark) / (0.5 * total), ev};
}
}  // namespace

TEST(SphSimpleShear, ZeroDilatancyAngleDoesNotDilate) {
  // ψ = 0: at steady plastic flow the plastic volume change 9 λ̇ sin ψ is zero. Tolerance: the
  // late dilation ratio Δε_v/Δγ below 1e-3 (it is 0.35 for ψ = 2°).
  const ShearResult r = shear(0.0);
  EXPECT_LT(std::abs(r.volumetric_strain_rate_ratio), 1e-3);
}

TEST(SphSimpleShear, PositiveDilatancyAngleDilatesAtTheTheoreticalRate) {
  // Steady state with σ_yy fixed, ε̇_xx = ε̇_zz = 0 and g = √J2 + 3 I1 sin ψ: s_xx = s_zz =
  // −6 √J2 sin ψ, s_yy = 12 √J2 sin ψ, s_xy = √J2 √(1 − 108 sin²ψ), hence
  // ε̇_v/γ̇ = 9 sin ψ / √(1 − 108 sin²ψ) (small-strain; Jaumann terms are O(σ/G) ≈ 1e-3).
  // Tolerance 2 %.
  for (double psi : {1.0, 2.0, 4.0}) {
    const double sp = std::sin(psi * std::numbers::pi / 180.0);
    const double expected = 9.0 * sp / std::sqrt(1.0 - 108.0 * sp * sp);
    const ShearResult r = shear(psi);
    EXPECT_GT(r.volumetric_strain, 0.0);
    EXPECT_NEAR(r.volumetric_strain_rate_ratio, expected, 0.02 * expected) << "psi " << psi;
  }
}

TEST(SphSimpleShear, MatchedPotentialDilatesAtItsRate) {
  // General α_ψ: s_zz = −2 α_ψ √J2, s_xy = √J2 √(1 − 12 α_ψ²), ε̇_v/γ̇ = 3 α_ψ/√(1 − 12 α_ψ²);
  // α_ψ = tan ψ/√(9 + 12 tan²ψ) for the matched potential. Tolerance 2 %.
  for (double psi : {5.0, 10.0, 20.0}) {
    const double t = std::tan(psi * std::numbers::pi / 180.0);
    const double a = t / std::sqrt(9.0 + 12.0 * t * t);
    const double expected = 3.0 * a / std::sqrt(1.0 - 12.0 * a * a);
    const ShearResult r = shear(psi, DilatancyPotential::matched);
    EXPECT_GT(r.volumetric_strain, 0.0);
    EXPECT_NEAR(r.volumetric_strain_rate_ratio, expected, 0.02 * expected) << "psi " << psi;
  }
}

// Drucker–Prager constitutive update (PHYSICS.md §2 Constitutive model) as pure functions.
#include "granflow/sph/drucker_prager.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace granflow::sph;

namespace {
constexpr double deg = std::numbers::pi / 180.0;
DruckerPrager paper_material(double psi_deg = 5.0, double c = 0.0) {
  return make_drucker_prager(5.84e6, 0.3, 21.9 * deg, psi_deg * deg, c);
}
PlaneStress add(const PlaneStress& a, const PlaneStress& b, double s) {
  return {a.xx + s * b.xx, a.yy + s * b.yy, a.zz + s * b.zz, a.xy + s * b.xy};
}
// A stress exactly on the yield surface: mean stress p (compression < 0) and a deviator along
// the unit direction d (traceless), scaled to √J2 = −α I1 + k_c.
PlaneStress on_surface(const DruckerPrager& m, double mean, PlaneStress d) {
  const double i1 = 3.0 * mean;
  const Invariants v = invariants(d);
  const double scale = (-m.alpha_phi * i1 + m.k_c) / std::sqrt(v.j2);
  return {mean + scale * v.s.xx, mean + scale * v.s.yy, mean + scale * v.s.zz, scale * v.s.xy};
}
}  // namespace

TEST(DruckerPrager, ConstantsOfThePaperMaterial) {
  // Reference values in data/column_collapse_al_rods_material_params.csv: α_φ = 0.121543 for
  // φ = 21.9° (tolerance 1e-6, the file's 6 digits); K, G from E = 5.84 MPa, ν = 0.3.
  const DruckerPrager m = paper_material();
  EXPECT_NEAR(m.alpha_phi, 0.121543, 1e-6);
  EXPECT_NEAR(m.bulk_modulus, 5.84e6 / 1.2, 1e-6);
  EXPECT_NEAR(m.shear_modulus, 5.84e6 / 2.6, 1e-6);
  EXPECT_NEAR(make_drucker_prager(5.84e6, 0.3, 21.9 * deg, 0, 1000.0).k_c, 907.043, 1e-3);
}

TEST(DruckerPrager, ElasticStepIsHooke) {
  // Inside the surface the rate is 2G ė + K ε̇_v δ exactly (round-off tolerance 1e-9 relative).
  const DruckerPrager m = paper_material();
  const PlaneStress s{-1500.0, -2000.0, -1500.0, 0.0};
  ASSERT_LT(yield_function(m, s), 0.0);
  const double e = -1e-3;  // uniaxial compression rate ε̇_yy
  const StressRateResult r = stress_rate(m, s, {0.0, 0.0, 0.0, e});
  const double K = m.bulk_modulus, G = m.shear_modulus;
  EXPECT_NEAR(r.rate.yy, (K + 4.0 * G / 3.0) * e, 1e-9 * K);
  EXPECT_NEAR(r.rate.xx, (K - 2.0 * G / 3.0) * e, 1e-9 * K);
  EXPECT_NEAR(r.rate.zz, (K - 2.0 * G / 3.0) * e, 1e-9 * K);
  EXPECT_NEAR(r.rate.xy, 0.0, 1e-9 * K);
  EXPECT_EQ(r.lambda_dot, 0.0);
  // Shear: σ̇_xy = G γ̇ plus the Jaumann term ω (σ_yy − σ_xx) with ω = γ̇/2 for v_x = γ̇ y.
  const StressRateResult sh = stress_rate(m, s, {0.0, 1e-3, 0.0, 0.0});
  EXPECT_NEAR(sh.rate.xy, G * 1e-3 + 0.5e-3 * (s.yy - s.xx), 1e-9 * G);
  EXPECT_NEAR(sh.rate.xx, 0.0, 1e-9 * G);  // σ_xy = 0: no rotation of the normal stresses
}

TEST(DruckerPrager, PlasticMultiplierKeepsTheStressOnTheSurface) {
  // Consistency: with λ̇ from PHYSICS.md (denominator 27 α_φ K sin ψ + G), ḟ = 0, so
  // f(σ + δt σ̇) = O(δt²). With δt σ̇ ~ 1e-3 of the stress, |f| / √J2 < 1e-5 (first-order
  // error would be ~1e-3). Holds for ψ = 0, 5°, 20° and with cohesion; spin-free L.
  for (double psi : {0.0, 5.0, 20.0})
    for (double c : {0.0, 500.0}) {
      const DruckerPrager m = paper_material(psi, c);
      const PlaneStress s = on_surface(m, -3000.0, {0.3, -0.5, 0.2, 0.4});
      ASSERT_NEAR(yield_function(m, s), 0.0, 1e-9 * 3000.0);
      const VelocityGradient l{-0.4, 0.7, 0.7, 0.1};  // symmetric: no Jaumann rotation
      const StressRateResult r = stress_rate(m, s, l);
      EXPECT_GT(r.lambda_dot, 0.0);
      const double rate_norm = std::abs(r.rate.xx) + std::abs(r.rate.yy) + std::abs(r.rate.xy);
      const double dt = 1e-3 * 3000.0 / rate_norm;
      const PlaneStress next = add(s, r.rate, dt);
      const double sqrt_j2 = std::sqrt(invariants(s).j2);
      EXPECT_LT(std::abs(yield_function(m, next)) / sqrt_j2, 1e-5) << "psi " << psi << " c " << c;
      // Without the plastic correction the stress would leave the surface at first order.
      const StressRateResult el =
          stress_rate(make_drucker_prager(5.84e6, 0.3, 21.9 * deg, psi * deg, c, true), s, l);
      EXPECT_GT(yield_function(m, add(s, el.rate, dt)) / sqrt_j2, 1e-4);
      // Equivalent plastic strain rate is λ̇/√3 (deviatoric part of λ̇ ∂g/∂σ).
      EXPECT_NEAR(r.plastic_strain_rate, r.lambda_dot / std::sqrt(3.0), 1e-15);
    }
}

TEST(DruckerPrager, UnloadingFromTheSurfaceIsElastic) {
  const DruckerPrager m = paper_material();
  const PlaneStress s = on_surface(m, -3000.0, {0.3, -0.5, 0.2, 0.4});
  // Reverse the deviatoric loading direction: s:ε̇ < 0 and compression: λ̇ = 0.
  const StressRateResult r = stress_rate(m, s, {-0.3, -0.4, -0.4, 0.5});
  EXPECT_EQ(r.lambda_dot, 0.0);
}

TEST(DruckerPrager, TensionCrackingReturnsToTheApex) {
  // c = 0: the apex is I1 = 0. A tensile state is shifted to I1 = 0, then its deviator scaled
  // to zero (√J2 ≤ −α I1 + k_c = 0). Tolerance: round-off of the stress scale (1e-9).
  const DruckerPrager m = paper_material();
  PlaneStress s{500.0, 200.0, 100.0, 50.0};
  const ReturnResult r = return_to_yield(m, s);
  EXPECT_TRUE(r.cracked);
  EXPECT_NEAR(s.xx + s.yy + s.zz, 0.0, 1e-9);
  EXPECT_NEAR(std::sqrt(invariants(s).j2), 0.0, 1e-9);
  // With cohesion: I1 is moved to k_c/α_φ exactly, where −α I1 + k_c = 0, so the scaling
  // then removes the deviator: the state is the apex of the cone.
  const DruckerPrager mc = paper_material(5.0, 2000.0);
  PlaneStress t{9000.0, 8000.0, 7000.0, 10.0};
  const PlaneStress before = t;
  ASSERT_TRUE(return_to_yield(mc, t).cracked);
  EXPECT_NEAR(t.xx + t.yy + t.zz, mc.k_c / mc.alpha_phi, 1e-8);
  EXPECT_LE(yield_function(mc, t), 1e-9 * 9000.0);
  EXPECT_NEAR(t.xx, t.yy, 1e-9);
  EXPECT_NEAR(t.xy, 0.0, 1e-12);
  (void)before;
}

TEST(DruckerPrager, ScalingKeepsMeanStressAndDirection) {
  const DruckerPrager m = paper_material();
  PlaneStress s{-1000.0, -5000.0, -2000.0, 800.0};
  ASSERT_GT(yield_function(m, s), 0.0);
  const Invariants before = invariants(s);
  const ReturnResult r = return_to_yield(m, s);
  EXPECT_TRUE(r.scaled);
  EXPECT_FALSE(r.cracked);
  EXPECT_GT(r.plastic_strain, 0.0);
  const Invariants after = invariants(s);
  EXPECT_NEAR(after.i1, before.i1, 1e-9);
  EXPECT_NEAR(yield_function(m, s), 0.0, 1e-9 * 5000.0);  // exactly on the surface
  const double k = after.s.xy / before.s.xy;
  EXPECT_NEAR(after.s.xx, k * before.s.xx, 1e-9);
  EXPECT_NEAR(after.s.yy, k * before.s.yy, 1e-9);
}

TEST(DruckerPrager, EveryReturnedStressIsAdmissible) {
  // 20000 random states (tension and compression, with and without cohesion): after the return
  // f ≤ 1e-12 × stress scale; states already inside are left unchanged bit for bit.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  for (double c : {0.0, 1500.0}) {
    const DruckerPrager m = paper_material(5.0, c);
    for (int k = 0; k < 10000; ++k) {
      PlaneStress s{u(rng), u(rng), u(rng), 0.3 * u(rng)};
      const PlaneStress before = s;
      const bool inside =
          yield_function(m, s) <= 0.0 && -m.alpha_phi * (s.xx + s.yy + s.zz) + m.k_c >= 0.0;
      return_to_yield(m, s);
      EXPECT_LE(yield_function(m, s), 1e-12 * 4e4);
      if (inside) {
        EXPECT_EQ(s.xx, before.xx);
        EXPECT_EQ(s.xy, before.xy);
      }
    }
  }
}

TEST(DruckerPrager, TensionCrackingReportsTheOpening) {
  // The cracking removes ΔI1 = I1 (c = 0) from the stress; the opening is the volumetric strain
  // that would carry it, ΔI1/(3K). Tolerance: round-off.
  const DruckerPrager m = paper_material();
  PlaneStress s{600.0, 300.0, 150.0, 40.0};
  const ReturnResult r = return_to_yield(m, s);
  ASSERT_TRUE(r.cracked);
  EXPECT_NEAR(r.opening, 1050.0 / (3.0 * m.bulk_modulus), 1e-12 * 1050.0 / m.bulk_modulus);
  PlaneStress c{-600.0, -300.0, -150.0, 0.0};
  EXPECT_EQ(return_to_yield(m, c).opening, 0.0);
}

namespace {
// The solver's per-step constitutive sequence (sph_solver.cpp) for a homogeneous in-plane
// areal rate ev: crack closure, explicit stress rate, return, opening bookkeeping.
struct CycleState {
  PlaneStress s;
  double opening = 0.0;
};
void cycle_step(const DruckerPrager& m, CycleState& c, double ev, double dt, bool closure) {
  VelocityGradient l{0.5 * ev, 0.0, 0.0, 0.5 * ev};
  if (closure) c.opening -= close_cracks(l, c.opening, dt);
  c.s = add(c.s, stress_rate(m, c.s, l).rate, dt);
  const ReturnResult r = return_to_yield(m, c.s);
  if (closure) c.opening += r.opening;
}
}  // namespace

TEST(DruckerPrager, CrackClosureCarriesNoStressUntilTheCracksClose) {
  // Expand a stress-free, cohesionless point by an areal strain of 1e-3 (it cracks every step),
  // compress it back by the same strain, then 2e-4 further. With crack closure the stress stays
  // zero until the cracks have closed, and the last 2e-4 gives the elastic I1 = −3K × 2e-4
  // (in-plane isotropic compression stays inside the cone for φ = 21.9°); without it the
  // compression back already loads it (I1 = −3K × 1.2e-3). Tolerance: 1e-9 relative.
  const DruckerPrager m = paper_material(0.0);
  const double dt = 1e-5, rate = 1.0;  // 1e-5 areal strain per step
  for (bool closure : {true, false}) {
    CycleState c;
    for (int k = 0; k < 100; ++k) cycle_step(m, c, rate, dt, closure);
    if (closure) {
      EXPECT_NEAR(c.opening, 1e-3, 1e-12);
    }
    for (int k = 0; k < 100; ++k) cycle_step(m, c, -rate, dt, closure);
    const double i1_back = c.s.xx + c.s.yy + c.s.zz;
    for (int k = 0; k < 20; ++k) cycle_step(m, c, -rate, dt, closure);
    const double i1 = c.s.xx + c.s.yy + c.s.zz;
    const double k3 = 3.0 * m.bulk_modulus;
    if (closure) {
      EXPECT_NEAR(i1_back, 0.0, 1e-9 * k3 * 1e-3);
      EXPECT_NEAR(c.opening, 0.0, 1e-15);
      EXPECT_NEAR(i1, -k3 * 2e-4, 1e-9 * k3 * 2e-4);
    } else {
      EXPECT_NEAR(i1, -k3 * 1.2e-3, 1e-9 * k3 * 1.2e-3);
    }
  }
}

TEST(DruckerPrager, DilatancyCutOffFadesLinearly) {
  // ψ fades linearly with the dilation ρ0/ρ − 1 and vanishes at the cut-off (docs/sph.md).
  EXPECT_DOUBLE_EQ(dilatancy_scale(0.0, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(dilatancy_scale(-0.01, 0.1), 1.0);  // compressed: full ψ
  EXPECT_DOUBLE_EQ(dilatancy_scale(0.05, 0.1), 0.5);
  EXPECT_DOUBLE_EQ(dilatancy_scale(0.1, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(dilatancy_scale(0.3, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(dilatancy_scale(0.3, 0.0), 1.0);  // 0: constant ψ
}

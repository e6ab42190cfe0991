// The coarse-grained free surface (docs/measures.md) on blocks of particles whose continuum
// answer is known: it must not depend on the particle spacing or arrangement, and a lone
// particle must not count as deposit.
#include "granflow/analysis/coarse_grained_surface.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "granflow/analysis/measures.hpp"
#include "granflow/core/error.hpp"

namespace granflow {
namespace {

constexpr double kW = 0.2, kH = 0.1;  // the paper's column, against the back wall x = 0
constexpr double kWidth = 0.005;      // w, the default
constexpr double kThreshold = 0.002;  // the run-out threshold

/// A lattice filling [0, kW] × [0, kH] with cells dx × dy, each particle standing for its cell
/// (SPH: V = m/ρ = Δx Δy).
ParticleFrame lattice_block(double dx, double dy) {
  ParticleFrame f;
  const int nx = static_cast<int>(std::lround(kW / dx)),
            ny = static_cast<int>(std::lround(kH / dy));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) f.positions.push_back({(i + 0.5) * dx, (j + 0.5) * dy, 0.0});
  f.extents.assign(f.size(), 0.5 * dy);
  f.half_widths.assign(f.size(), 0.5 * dx);
  f.volumes.assign(f.size(), dx * dy);
  return f;
}

/// A DEM-like random packing of the same block: disks of the paper's 1.6 and 3.0 mm (3:2 by
/// mass), one per square cell of side `cell`, each at a uniformly random point of its cell.
/// Overlaps are not removed: the coarse-grained field sees only centres and areas.
ParticleFrame random_block(double cell, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Number fractions from the mass fractions 0.6 / 0.4: n ∝ m_k / d_k².
  const double ns = 0.6 / (1.6 * 1.6), nl = 0.4 / (3.0 * 3.0);
  const double p_small = ns / (ns + nl);
  ParticleFrame f;
  const int nx = static_cast<int>(std::lround(kW / cell)),
            ny = static_cast<int>(std::lround(kH / cell));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double x = (i + u(rng)) * cell, y = (j + u(rng)) * cell;
      f.positions.push_back({x, y, 0.0});
      f.extents.push_back(u(rng) < p_small ? 0.0008 : 0.0015);
    }
  return f;
}

CoarseGrainingSettings settings() {
  CoarseGrainingSettings s;
  s.width = kWidth;
  s.x_min = 0.0;
  s.x_max = 0.6;
  return s;
}

/// Mean of S over the columns whose kernel sees neither the back wall's nor the toe's edge.
double interior_height(const Profile& p) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i)
    if (p.x[i] >= 3 * kWidth && p.x[i] <= kW - 3 * kWidth) sum += p.y[i], ++n;
  return sum / n;
}

TEST(CoarseGrainedSurface, LatticeBlockAtTwoSpacingsHasTheBlocksSurface) {
  // For a lattice the field is the midpoint rule of the continuum block's φ_b ∫∫ W. The
  // Gaussian is smooth and its odd derivatives vanish on the block's edges at the crossing, so
  // the only error of order Δ comes from the jumps of the cut at ±3w: δφ/φ_b <= Δ g(3w) per
  // axis = Δ e^{-9/2} / (√(2π) w erf(3/√2)) = 0.0045 Δ/w, and with |∂φ/∂n| = φ_b/(√(2π) w) at
  // the edge, δS <= 2 · 0.0045 Δ √(2π) = 0.023 Δ. Linear interpolation between nodes w/4 apart
  // at the crossing, an inflection of φ, adds < 0.003 w. Tolerance: 0.023 Δmax + 0.003 w.
  const auto s = settings();
  const CoarseGrainedSurface fine = coarse_grained_surface(lattice_block(0.002, 0.002), s);
  const CoarseGrainedSurface sph = coarse_grained_surface(lattice_block(kW / 51, kH / 26), s);
  const double tol = 0.023 * (kW / 51) + 0.003 * kWidth;
  // The block's toe is a vertical edge, which the profile, linear between grid columns dx
  // apart, places only to within one step: the run-out to dx, the area to H dx / 2.
  const double dx = fine.node_spacing;
  EXPECT_NEAR(dx, 0.6 / 480, 1e-15);  // w/4 rounded to divide the floor
  // Inside, φ = 1 to within the cut's jumps, 0.0045 Δ/w per axis.
  EXPECT_NEAR(fine.bulk_fraction, 1.0, 2 * 0.0045 * 0.002 / kWidth);
  EXPECT_NEAR(sph.bulk_fraction, 1.0, 2 * 0.0045 * (kW / 51) / kWidth);
  for (const auto* g : {&fine, &sph}) {
    const Profile& p = g->surface;
    // Away from the toe's edge (3w) S is the block's top, at the wall included (mirrored).
    for (std::size_t i = 0; i < p.x.size() && p.x[i] <= kW - 3 * kWidth; ++i)
      EXPECT_NEAR(p.y[i], kH, tol) << "x = " << p.x[i];
    // The run-out at 2 mm: Φ((W − x)/w) (Φ((H − 2 mm)/w) − Φ((−H − 2 mm)/w)) = 1/2 puts it at
    // x = W (the second factor is 1 to 1e-20).
    EXPECT_NEAR(runout(p, kThreshold), kW, tol + dx);
    EXPECT_NEAR(height_at(p, 0.0), kH, tol);
    // The area: the block's, less the toe's rounded top corner, where S = H − w Φ⁻¹(1/(2Φ(u))),
    // u = (W − x)/w, which takes w² ∫₀^∞ Φ⁻¹(1/(2Φ(u))) du = 0.865 w² (numerical quadrature).
    EXPECT_NEAR(area(p), kW * kH - 0.865 * kWidth * kWidth, tol * kW + 0.5 * kH * dx);
  }
  // The two spacings give the same surface at every grid column except those next to a piece
  // steeper than 1 (the vertical toe, which either may place at its grid column or the next):
  // there a shift δx of the edge moves S by more than δx.
  const Profile& a = fine.surface;
  const Profile& b = sph.surface;
  ASSERT_EQ(a.x.size(), b.x.size());
  auto steep = [&](const Profile& p, std::size_t i) {
    return std::abs(p.y[i + 1] - p.y[i]) > p.x[i + 1] - p.x[i];
  };
  for (std::size_t i = 1; i + 1 < a.x.size(); ++i) {
    if (steep(a, i - 1) || steep(a, i) || steep(b, i - 1) || steep(b, i)) continue;
    EXPECT_NEAR(a.y[i], b.y[i], 2 * tol) << "x = " << a.x[i];
  }
  EXPECT_NEAR(area(a), area(b), 2 * tol * kW + kH * dx);
  EXPECT_NEAR(runout(a, kThreshold), runout(b, kThreshold), 2 * (tol + dx));
}

TEST(CoarseGrainedSurface, RandomPackingGivesTheLatticesSurface) {
  // One disk per cell of side Δ at a uniform random point: the expected field is the block's.
  // The noise at the surface (half the kernel inside) has variance
  //   σ² = s²/(Δ² 8π w²) + Ā²/(192π w⁴)   (area spread s, mean Ā = φ_b Δ², positions over the
  // cell), and with |∂φ/∂y| = φ_b/(√(2π) w) the surface moves by σ_S = (Δ/2) √(cv² + Δ²/(24 w²)),
  // cv = s/Ā (= 0.66 for the 1.6/3.0 mm mix). The noise is correlated over 2√π w, so the mean
  // height over a length L has σ_S / √(L / (2√π w)); at the run-out, 2 mm above the floor, the
  // floor's mirror image doubles the kernel: σ_x <= √2 σ_S. Tolerances: 3σ (a fixed seed, so
  // the test is deterministic; 3σ is what a fair realisation meets).
  const double cell = kH / 53;  // 1.89 mm, dividing W and H: Ā / Δ² = φ_b = 0.79, Ā = 2.82 mm²
  const double ns = 0.6 / (1.6 * 1.6), nl = 0.4 / (3.0 * 3.0);
  const double as = std::numbers::pi * 0.8e-3 * 0.8e-3, al = std::numbers::pi * 1.5e-3 * 1.5e-3;
  const double ps = ns / (ns + nl);
  const double mean_a = ps * as + (1 - ps) * al;
  const double cv = std::sqrt(ps * (1 - ps)) * (al - as) / mean_a;
  const double sigma_s = 0.5 * cell * std::sqrt(cv * cv + cell * cell / (24 * kWidth * kWidth));
  const double interior = kW - 6 * kWidth;
  const double tol_height =
      3 * sigma_s / std::sqrt(interior / (2 * std::sqrt(std::numbers::pi) * kWidth));
  // Plus one grid step for the block's vertical toe (see the lattice test).
  const double tol_runout = 3 * std::sqrt(2.0) * sigma_s + 0.6 / 480;

  const auto s = settings();
  const CoarseGrainedSurface lat = coarse_grained_surface(lattice_block(kW / 51, kH / 26), s);
  const CoarseGrainedSurface pack = coarse_grained_surface(random_block(cell, 17), s);
  EXPECT_NEAR(pack.bulk_fraction, mean_a / (cell * cell), 0.05 * pack.bulk_fraction);
  EXPECT_NEAR(interior_height(pack.surface), interior_height(lat.surface), tol_height)
      << "σ_S = " << sigma_s;
  EXPECT_NEAR(runout(pack.surface, kThreshold), runout(lat.surface, kThreshold), tol_runout)
      << "σ_S = " << sigma_s;
}

TEST(CoarseGrainedSurface, ALoneParticleFarFromTheDepositIsNotDeposit) {
  // A lone particle's peak φ, even on the floor with its mirror image, is at most
  // 2 V g(0)² = V / (π w² erf(3/√2)²): for an SPH particle (V = Δx Δy = 15 mm²) 0.19 and a 3 mm
  // disk 0.09, both below φ_b / 2 (0.5 and 0.4): S stays 0 there and the run-out is unchanged.
  const auto s = settings();
  const ParticleFrame block = lattice_block(kW / 51, kH / 26);
  const double base = runout(coarse_grained_surface(block, s).surface, kThreshold);
  for (const double v : {(kW / 51) * (kH / 26), std::numbers::pi * 1.5e-3 * 1.5e-3}) {
    ParticleFrame f = block;
    f.positions.push_back({0.45, 0.0019, 0.0});
    f.extents.push_back(0.0019);
    f.half_widths.push_back(0.0019);
    f.volumes.push_back(v);
    const CoarseGrainedSurface g = coarse_grained_surface(f, s);
    EXPECT_NEAR(runout(g.surface, kThreshold), base, 1e-12) << "V = " << v;
    EXPECT_NEAR(height_at(g.surface, 0.45), 0.0, 1e-15) << "V = " << v;
  }
}

TEST(CoarseGrainedSurface, ColumnMeasuresUseItByDefaultAndReportTheFarthestParticle) {
  // The measures' run-out is the coarse-grained one; the farthest particle (bin tops) is the
  // lone grain's edge.
  ParticleFrame f = lattice_block(kW / 51, kH / 26);
  f.positions.push_back({0.45, 0.0015, 0.0});
  f.extents.push_back(0.0015);
  f.half_widths.push_back(0.0015);
  f.volumes.push_back(std::numbers::pi * 1.5e-3 * 1.5e-3);
  auto m = make_column_measures(ColumnMeasureSettings{});
  EXPECT_EQ(m->surface_definition(), "coarse_grained");
  const FrameMeasures fm = m->at_frame(f);
  const double tol = 0.023 * (kW / 51) + 0.003 * kWidth;  // as in the lattice test
  double runout_m = 0, farthest = 0, wall = 0, area_m2 = 0;
  for (const auto& q : fm.values) {
    if (q.name == "runout_m") runout_m = q.value;
    if (q.name == "runout_farthest_m") farthest = q.value;
    if (q.name == "height_at_wall_m") wall = q.value;
    if (q.name == "deposit_area_m2") area_m2 = q.value;
  }
  const double dx = 0.6 / 480;
  EXPECT_NEAR(runout_m, kW, tol + dx);
  // The grain's edge 0.4515, found by bins of the smallest width 3 mm (the grain's diameter).
  EXPECT_GT(farthest, 0.45);
  EXPECT_LT(farthest, 0.4515 + 0.003);
  EXPECT_NEAR(wall, kH, tol);
  EXPECT_NEAR(area_m2, kW * kH - 0.865 * kWidth * kWidth, tol * kW + 0.5 * kH * dx);
}

TEST(CoarseGrainedSurface, WidthMustBePositive) {
  auto s = settings();
  s.width = 0.0;
  EXPECT_THROW(coarse_grained_surface(ParticleFrame{}, s), InputError);
}

}  // namespace
}  // namespace granflow

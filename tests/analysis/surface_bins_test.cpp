// The bin-top surface on an SPH-like lattice whose spacings differ in x and y (PHYSICS.md §4):
// the bins' x cover is the particle's half-width Δx/2, its top y + Δy/2.
#include "granflow/analysis/surface_bins.hpp"

#include <gtest/gtest.h>

#include "granflow/analysis/profile.hpp"

namespace granflow {
namespace {

// The shipped SPH column: 51 × 26 particles on 0.20 × 0.10 m, Δx = 3.922 mm, Δy = 3.846 mm.
constexpr double kW = 0.2, kH = 0.1;
constexpr int kNx = 51, kNy = 26;
constexpr double kDx = kW / kNx, kDy = kH / kNy;

ParticleFrame lattice_column() {
  ParticleFrame f;
  for (int i = 0; i < kNx; ++i)
    for (int j = 0; j < kNy; ++j) f.positions.push_back({(i + 0.5) * kDx, (j + 0.5) * kDy, 0.0});
  f.extents.assign(f.size(), 0.5 * kDy);
  f.half_widths.assign(f.size(), 0.5 * kDx);
  return f;
}

TEST(SurfaceBins, LatticeWithUnequalSpacingsLeavesNoBinInTheColumnEmpty) {
  const ParticleFrame f = lattice_column();
  // The default bin is the particle's width in x, Δx: the bins line up with the lattice's
  // columns, every bin over the column holds its column's particles and S = H there.
  const double bw = default_bin_width(f);
  EXPECT_NEAR(bw, kDx, 1e-15);
  const SurfaceBins b = surface_bins(f, bw, 0.0, 0.6);
  for (std::size_t i = 0; i < b.size() && b.centre(i) < kW; ++i) {
    EXPECT_EQ(b.count[i], kNy) << "bin at x = " << b.centre(i);
    EXPECT_NEAR(b.top[i], kH, 1e-12) << "bin at x = " << b.centre(i);
  }
  // The profile is H up to the last centre W − Δx/2 and falls to 0 at W + Δx/2: its area is
  // H (W − Δx/2) + H Δx/2 = H W exactly (up to rounding).
  const Profile p = free_surface(f, bw, 0.0, 0.6);
  EXPECT_NEAR(area(p), kW * kH, 1e-12);
  EXPECT_NEAR(height_at(p, 0.0), kH, 1e-12);
}

TEST(SurfaceBins, BinsNarrowerThanDxStillSeeTheWholeColumn) {
  // Bins of Δy < Δx: every bin centre in [0, W) lies within Δx/2 of a lattice column, so none
  // is empty. The profile's drop from H to 0 lies between the last bin centre under the column
  // and the next one (Δy apart, around x = W): the area is H W to within H Δy / 2.
  const ParticleFrame f = lattice_column();
  const SurfaceBins b = surface_bins(f, kDy, 0.0, 0.6);
  for (std::size_t i = 0; i < b.size() && b.centre(i) < kW; ++i) {
    EXPECT_GT(b.count[i], 0) << "empty bin at x = " << b.centre(i);
    EXPECT_NEAR(b.top[i], kH, 1e-12) << "bin at x = " << b.centre(i);
  }
  EXPECT_NEAR(area(free_surface(f, kDy, 0.0, 0.6)), kW * kH, 0.5 * kH * kDy);
}

}  // namespace
}  // namespace granflow

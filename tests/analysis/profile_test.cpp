// Free surface, run-out, height, area, discrepancy and the reference-profile reader on shapes
// with known answers (PHYSICS.md §4).
#include "granflow/analysis/profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "granflow/core/error.hpp"

namespace granflow {
namespace {

// Exact arithmetic up to rounding: a few ulps of the values involved.
constexpr double kExact = 1e-12;

ParticleFrame frame_of(const std::vector<std::array<double, 3>>& x, double radius) {
  ParticleFrame f;
  f.positions = x;
  f.extents.assign(x.size(), radius);
  return f;
}

TEST(Area, TriangleIsHalfBaseTimesHeight) {
  const Profile tri{{0.0, 0.2, 0.4}, {0.0, 0.1, 0.0}};
  EXPECT_NEAR(area(tri), 0.5 * 0.4 * 0.1, kExact);
  const Profile ramp{{0.0, 0.4}, {0.1, 0.0}};
  EXPECT_NEAR(area(ramp), 0.02, kExact);
}

TEST(Runout, KnownRampCrossesThresholdByInterpolation) {
  // Flat at 0.1 m to x = 0.1, linear down to 0 at x = 0.3, flat 0 to the floor end.
  const Profile p{{0.0, 0.1, 0.3, 0.6}, {0.1, 0.1, 0.0, 0.0}};
  // S = 0.002 where 0.1 (1 − (x − 0.1)/0.2) = 0.002: x = 0.1 + 0.2 · 0.098 / 0.1 = 0.296.
  EXPECT_NEAR(runout(p, 0.002), 0.296, kExact);
  EXPECT_NEAR(runout(p, 0.0), 0.3, kExact);
  // Nothing above the threshold: x_min.
  EXPECT_EQ(runout(Profile{{0.05, 0.6}, {0.001, 0.0}}, 0.002), 0.05);
  // Material up to the last point: the last point.
  EXPECT_EQ(runout(Profile{{0.0, 0.6}, {0.1, 0.05}}, 0.002), 0.6);
}

TEST(Runout, ConnectedToeIgnoresGrainsBeyondAGap) {
  // Deposit ramping to 0 at x = 0.3 (2 mm crossing at 0.296), a 5 mm grain alone at
  // x ≈ 0.40–0.405 and another heap at 0.31–0.32 (gap from 0.296: < 2 cm).
  const Profile p{{0.0, 0.1, 0.3, 0.31, 0.315, 0.32, 0.40, 0.4025, 0.405, 0.6},
                  {0.1, 0.1, 0.0, 0.0, 0.004, 0.0, 0.0, 0.005, 0.0, 0.0}};
  // The first heap's down-crossing: S from 0.004 at 0.315 to 0 at 0.32, 2 mm at 0.3175.
  EXPECT_NEAR(runout_connected(p, 0.002, 0.02), 0.3175, kExact);
  // A 1 cm gap limit stops at the deposit: the heap starts 0.0165 m after the crossing.
  EXPECT_NEAR(runout_connected(p, 0.002, 0.01), 0.296, kExact);
  // No limit: the farthest grain, as runout().
  EXPECT_NEAR(runout_connected(p, 0.002, 1e9), runout(p, 0.002), kExact);
  EXPECT_EQ(runout_connected(Profile{{0.0, 0.6}, {0.001, 0.0}}, 0.002, 0.01), 0.0);
}

TEST(HeightAt, InterpolatesAndIsZeroOutside) {
  const Profile p{{0.0, 0.1, 0.3}, {0.1, 0.1, 0.0}};
  EXPECT_NEAR(height_at(p, 0.2), 0.05, kExact);
  EXPECT_NEAR(height_at(p, 0.0), 0.1, kExact);
  EXPECT_NEAR(height_at(p, 0.3), 0.0, kExact);
  EXPECT_EQ(height_at(p, -0.01), 0.0);
  EXPECT_EQ(height_at(p, 0.31), 0.0);
}

TEST(Discrepancy, RectangleAgainstTriangle) {
  // Initial column 0.2 × 0.1 against the ramp (0, 0.1)–(0.4, 0). On [0, 0.2] the gap is x/4:
  // ∫ = 0.2²/8 = 0.005; on (0.2, 0.4] the rectangle is 0 and the ramp a triangle of 0.005.
  const Profile rect{{0.0, 0.2}, {0.1, 0.1}};
  const Profile tri{{0.0, 0.4}, {0.1, 0.0}};
  EXPECT_NEAR(discrepancy(rect, tri), 0.01, kExact);  // = 100 cm²
  EXPECT_NEAR(discrepancy(tri, rect), 0.01, kExact);
  EXPECT_NEAR(discrepancy(tri, tri), 0.0, kExact);
}

TEST(Discrepancy, CrossingLinesAreSplitAtTheCrossing) {
  // |x − (0.1 − x)| on [0, 0.1]: two triangles of base 0.05 and height 0.1 → 0.005.
  const Profile up{{0.0, 0.1}, {0.0, 0.1}};
  const Profile down{{0.0, 0.1}, {0.1, 0.0}};
  EXPECT_NEAR(discrepancy(up, down), 0.005, kExact);
}

TEST(Discrepancy, DifferentGridsAreInterpolated) {
  // The same line sampled on two grids: no discrepancy.
  const Profile a{{0.0, 0.1, 0.4}, {0.1, 0.075, 0.0}};
  const Profile b{{0.0, 0.25, 0.3, 0.4}, {0.1, 0.0375, 0.025, 0.0}};
  EXPECT_NEAR(discrepancy(a, b), 0.0, kExact);
}

TEST(FreeSurface, HighestTopPerBinAndZeroWhereEmpty) {
  // Bins of 0.01 over [0, 0.05): bin 0 holds two particles, bin 1 one, bin 3 one; 2 and 4 empty.
  const auto f = frame_of({{0.002, 0.01, 0},
                           {0.008, 0.03, 0},
                           {0.015, 0.02, 0},
                           {0.035, 0.004, 0},
                           {0.07, 0.5, 0}},  // outside the range: ignored
                          0.001);
  const Profile p = free_surface(f, 0.01, 0.0, 0.05);
  const std::vector<double> xs{0.0, 0.005, 0.015, 0.025, 0.035, 0.045, 0.05};
  const std::vector<double> ys{0.031, 0.031, 0.021, 0.0, 0.005, 0.0, 0.0};
  ASSERT_EQ(p.x.size(), xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    EXPECT_NEAR(p.x[i], xs[i], kExact) << i;
    EXPECT_NEAR(p.y[i], ys[i], kExact) << i;
  }
  EXPECT_THROW(free_surface(f, 0.0, 0.0, 0.05), InputError);
  EXPECT_THROW(free_surface(f, 0.01, 0.05, 0.05), InputError);
}

TEST(FreeSurface, AGrainCoversEveryBinCentreUnderIt) {
  // One disk of radius 3.5 mm at x = 0.0205 over 1 mm bins: bin centres 0.0175 … 0.0235 lie
  // within 3.5 mm of it (7 bins), all at its top 0.0135; the toe is the disk's edge region.
  const auto f = frame_of({{0.0205, 0.01, 0}}, 0.0035);
  const Profile p = free_surface(f, 0.001, 0.0, 0.05);
  int covered = 0;
  for (std::size_t i = 1; i + 1 < p.x.size(); ++i) {
    const bool under = std::abs(p.x[i] - 0.0205) <= 0.0035;
    EXPECT_NEAR(p.y[i], under ? 0.0135 : 0.0, kExact) << p.x[i];
    covered += under ? 1 : 0;
  }
  EXPECT_EQ(covered, 7);
}

TEST(FreeSurface, PackedRectangleGivesTheColumnsArea) {
  // A square packing of disks (d = 2 mm) filling 0 ≤ x ≤ 0.2, 0 ≤ y ≤ 0.1, bins of one d
  // aligned with the columns: every bin over the column has S = 0.1 exactly, so the profile is
  // (0, 0.1) … (0.199, 0.1), (0.201, 0) … and its area is 0.1·0.199 + 0.1·0.002/2 = 0.02 m².
  const double d = 0.002;
  std::vector<std::array<double, 3>> x;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 50; ++j) x.push_back({(i + 0.5) * d, (j + 0.5) * d, 0.0});
  const Profile p = free_surface(frame_of(x, d / 2), d, 0.0, 0.6);
  EXPECT_NEAR(area(p), 0.02, kExact);
  EXPECT_NEAR(height_at(p, 0.0), 0.1, kExact);
  // Toe: from 0.1 at x = 0.199 to 0 at 0.201, crossing 2 mm at 0.199 + 0.002 · 0.098/0.1.
  EXPECT_NEAR(runout(p, 0.002), 0.20096, kExact);
}

TEST(FreeSurface, TriangleOfParticlesWithinOneDiameter) {
  // Disks (d = 1 mm) on a square lattice wherever the disk lies under the ramp
  // y = 0.1 (1 − x/0.4). The binned surface lies within one lattice step of the ramp, so the
  // area is within d · L = 0.001 · 0.4 = 4e-4 m² of the triangle's 0.02 m² (a bound, 2 %).
  const double d = 0.001;
  std::vector<std::array<double, 3>> x;
  for (int i = 0; i < 400; ++i)
    for (int j = 0; j < 100; ++j) {
      const double xc = (i + 0.5) * d, yc = (j + 0.5) * d;
      if (yc + d / 2 <= 0.1 * (1.0 - xc / 0.4)) x.push_back({xc, yc, 0.0});
    }
  const Profile p = free_surface(frame_of(x, d / 2), d, 0.0, 0.6);
  EXPECT_NEAR(area(p), 0.02, 4e-4);
  // Tops sit on multiples of d at most one d under the ramp, so S > 2 mm (S >= 3 mm) ends
  // where the ramp is between 3 and 2 mm high, give or take the one-bin interpolation:
  // 0.4 (1 − 0.003/0.1) − d <= run-out <= 0.4 (1 − 0.002/0.1) + d.
  const double toe = runout(p, 0.002);
  EXPECT_GE(toe, 0.4 * (1 - 0.003 / 0.1) - d);
  EXPECT_LE(toe, 0.4 * (1 - 0.002 / 0.1) + d);
}

class ProfileCsv : public ::testing::Test {
 protected:
  std::filesystem::path path_ = std::filesystem::temp_directory_path() /
                                ("granflow_profile_" + std::to_string(::getpid()) + ".csv");
  void write(const std::string& s) { std::ofstream(path_) << s; }
  void TearDown() override { std::filesystem::remove(path_); }
};

TEST_F(ProfileCsv, ReadsCommentsHeaderAndSortsByX) {
  write("# digitised\nx_m,y_m\n0.3,0.0\n0.0,0.1\n0.1,0.1\n0.0,0.05\n");
  const Profile p = read_profile_csv(path_.string());
  ASSERT_EQ(p.x.size(), 3u);
  EXPECT_EQ(p.x[0], 0.0);
  EXPECT_EQ(p.y[0], 0.1);  // equal x: the top of the vertical edge
  EXPECT_EQ(p.x[2], 0.3);
}

TEST_F(ProfileCsv, SurfaceCsvKeepsTheLastTime) {
  write("time,x,y\n0,0,0.1\n0,0.2,0.1\n1.5,0,0.09\n1.5,0.2,0.05\n1.5,0.4,0\n");
  const Profile p = read_profile_csv(path_.string());
  ASSERT_EQ(p.x.size(), 3u);
  EXPECT_EQ(p.y[0], 0.09);
  EXPECT_EQ(p.x[2], 0.4);
}

TEST_F(ProfileCsv, MalformedLinesThrowWithTheLine) {
  write("x,y\n0,0.1\n0.1,abc\n");
  try {
    read_profile_csv(path_.string());
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
  }
  write("x,y\n0,0.1\n");
  EXPECT_THROW(read_profile_csv(path_.string()), InputError);  // one point only
  EXPECT_THROW(read_profile_csv("/nonexistent/profile.csv"), InputError);
}

}  // namespace
}  // namespace granflow

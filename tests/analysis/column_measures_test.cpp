// The column-collapse measures on a synthetic packed column with known answers.
#include <gtest/gtest.h>

#include "granflow/analysis/measures.hpp"

namespace granflow {
namespace {

double get(const std::vector<Quantity>& q, const std::string& k) {
  for (const auto& x : q)
    if (x.name == k) return x.value;
  ADD_FAILURE() << "no " << k;
  return 0.0;
}

ParticleFrame column(double width, double height, double d, double time) {
  ParticleFrame f;
  f.time = time;
  for (int i = 0; (i + 1) * d <= width + 1e-12; ++i)
    for (int j = 0; (j + 1) * d <= height + 1e-12; ++j)
      f.positions.push_back({(i + 0.5) * d, (j + 0.5) * d, 0.0});
  f.extents.assign(f.size(), d / 2);
  f.fields.push_back({"velocity", 3, std::vector<double>(3 * f.size(), 0.0)});
  return f;
}

TEST(ColumnMeasures, PackedColumnKnownValues) {
  // Square packing d = 2 mm of the 0.2 × 0.1 m column, bins = d (from the frame): see
  // profile_test PackedRectangle for the exact values. Reference: the rectangle itself ending at
  // x = 0.2, which differs from the binned profile only on [0.199, 0.201]: two triangles of
  // 0.001 × 0.05 / 2 → 5e-5 m² = 0.5 cm².
  ColumnMeasureSettings s;
  s.surface = SurfaceDefinition::bins;  // the bin-top values derived above
  s.x_max = 0.6;
  s.reference = Profile{{0.0, 0.2}, {0.1, 0.1}};
  auto m = make_column_measures(s);
  const auto f0 = m->at_frame(column(0.2, 0.1, 0.002, 0.0));
  EXPECT_NEAR(get(f0.values, "deposit_area_m2"), 0.02, 1e-12);
  const auto f1 = m->at_frame(column(0.2, 0.1, 0.002, 0.5));
  EXPECT_NEAR(get(f1.values, "runout_m"), 0.20096, 1e-12);
  EXPECT_NEAR(get(f1.values, "height_at_wall_m"), 0.1, 1e-12);
  EXPECT_NEAR(get(f1.values, "discrepancy_cm2"), 0.5, 1e-8);
  EXPECT_NEAR(get(f1.values, "max_speed_m_s"), 0.0, 1e-15);
  const auto sum = m->summary();
  EXPECT_NEAR(get(sum, "deposit_area_initial_m2"), 0.02, 1e-12);
  EXPECT_NEAR(get(sum, "runout_m"), 0.20096, 1e-12);
  EXPECT_NEAR(get(sum, "toe_stop_time_s"), 0.0, 1e-12);  // never moved
  EXPECT_NEAR(get(sum, "bin_width_m"), 0.002, 1e-15);
}

TEST(ColumnMeasures, DetachedGrainIsNotTheToe) {
  // The packed column plus one 2 mm grain resting at x = 0.5: the connected toe stays at
  // 0.20096 (exact, see above), the farthest grain's top (2 mm = the threshold, so add 1 µm)
  // gives the farthest run-out within its own bin: 0.5 ± one bin (2 mm).
  auto f = column(0.2, 0.1, 0.002, 0.0);
  f.positions.push_back({0.5, 0.001001, 0.0});
  f.extents.push_back(0.001);
  f.fields[0].values.insert(f.fields[0].values.end(), {0.0, 0.0, 0.0});
  ColumnMeasureSettings s;
  s.surface = SurfaceDefinition::bins;  // the gap rule is the bin-top run-out's
  auto m = make_column_measures(s);
  EXPECT_EQ(m->surface_definition(), "bins");
  const auto fm = m->at_frame(f);
  EXPECT_NEAR(get(fm.values, "runout_m"), 0.20096, 1e-12);
  EXPECT_NEAR(get(fm.values, "runout_farthest_m"), 0.5, 0.002);
}

TEST(ColumnMeasures, SameKeysEveryFrameAndToeStopTime) {
  ColumnMeasureSettings s;
  auto m = make_column_measures(s);
  const auto a = m->at_frame(column(0.2, 0.1, 0.002, 0.0));
  m->at_frame(column(0.3, 0.06, 0.002, 0.5));
  const auto c = m->at_frame(column(0.3, 0.06, 0.002, 1.0));
  ASSERT_EQ(a.values.size(), c.values.size());
  for (std::size_t i = 0; i < a.values.size(); ++i) EXPECT_EQ(a.values[i].name, c.values[i].name);
  // The toe reached its final place at t = 0.5 and stayed.
  EXPECT_NEAR(get(m->summary(), "toe_stop_time_s"), 0.5, 1e-12);
}

}  // namespace
}  // namespace granflow

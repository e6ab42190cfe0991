// The column measures of a frame split into parts, each measured on its own thread with the
// parts combined by reductions (as the ranks of an MPI run do), against the whole frame's.
#include <gtest/gtest.h>

#include <barrier>
#include <cmath>
#include <functional>
#include <span>
#include <thread>

#include "granflow/analysis/measures.hpp"

namespace granflow {
namespace {

/// The parts' shared table: each part posts its values, and every part combines all of them in
/// part order, as MPI_Allreduce does.
struct Table {
  explicit Table(int parts) : posted(static_cast<std::size_t>(parts)), sync(parts) {}
  std::vector<std::vector<double>> posted;
  std::barrier<> sync;
};

class ThreadReduction final : public RankReduction {
 public:
  ThreadReduction(Table& t, int part) : t_(t), part_(static_cast<std::size_t>(part)) {}
  using RankReduction::max;
  using RankReduction::sum;
  void sum(std::span<double> v) const override {
    combine(v, [](double a, double b) { return a + b; });
  }
  void max(std::span<double> v) const override {
    combine(v, [](double a, double b) { return std::max(a, b); });
  }

 private:
  void combine(std::span<double> v, const std::function<double(double, double)>& op) const {
    t_.posted[part_].assign(v.begin(), v.end());
    t_.sync.arrive_and_wait();
    for (std::size_t k = 0; k < v.size(); ++k) {
      double r = t_.posted[0].at(k);
      for (std::size_t p = 1; p < t_.posted.size(); ++p) r = op(r, t_.posted[p].at(k));
      v[k] = r;
    }
    t_.sync.arrive_and_wait();  // nobody posts again before every part has read
  }
  Table& t_;
  std::size_t part_;
};

/// A settled-looking column with a slope, a loose grain ahead of it and varied sizes and speeds.
ParticleFrame column(int dimension) {
  ParticleFrame f;
  f.dimension = dimension;
  const double d = 0.004;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; (j + 1) * d <= 0.1 - 0.0015 * i; ++j)
      for (int k = 0; k < (dimension == 3 ? 3 : 1); ++k) {
        const double r = 0.5 * d * (0.9 + 0.1 * std::sin(7.0 * i + 3.0 * j + k));
        f.positions.push_back({(i + 0.5) * d, (j + 0.5) * d, dimension == 3 ? (k + 0.5) * d : 0.0});
        f.extents.push_back(r);
      }
  f.positions.push_back({0.3, 0.0021, dimension == 3 ? 0.002 : 0.0});
  f.extents.push_back(0.0021);
  std::vector<double> v(3 * f.size());
  for (std::size_t p = 0; p < f.size(); ++p) {
    v[3 * p] = 0.3 * std::cos(0.37 * static_cast<double>(p));
    v[3 * p + 1] = -0.1 * std::sin(0.11 * static_cast<double>(p));
  }
  f.fields.push_back({"velocity", 3, v});
  return f;
}

/// The frame's particles with coordinate `axis` in [lo, hi), in their order.
ParticleFrame part_of(const ParticleFrame& f, int axis, double lo, double hi) {
  ParticleFrame out;
  out.dimension = f.dimension;
  out.time = f.time;
  out.fields.push_back({"velocity", 3, {}});
  for (std::size_t p = 0; p < f.size(); ++p) {
    const double c = f.positions[p][static_cast<std::size_t>(axis)];
    if (c < lo || c >= hi) continue;
    out.positions.push_back(f.positions[p]);
    out.extents.push_back(f.extents[p]);
    const double* v = f.fields[0].values.data() + 3 * p;
    out.fields[0].values.insert(out.fields[0].values.end(), v, v + 3);
  }
  return out;
}

void expect_same_measures(const std::vector<Quantity>& whole, const std::vector<Quantity>& part,
                          const std::string& label) {
  ASSERT_EQ(whole.size(), part.size()) << label;
  for (std::size_t k = 0; k < whole.size(); ++k) {
    EXPECT_EQ(whole[k].name, part[k].name) << label;
    // The sums run in another order: round-off, nothing more.
    EXPECT_NEAR(part[k].value, whole[k].value, 1e-12 * (1.0 + std::abs(whole[k].value)))
        << label << ": " << whole[k].name;
  }
}

std::string fmt_label(int dimension, const std::string& surface) {
  return std::to_string(dimension) + "D " + surface;
}

void check_parts_agree(int dimension, SurfaceDefinition surface) {
  const std::string label =
      fmt_label(dimension, surface == SurfaceDefinition::bins ? "bins" : "coarse_grained");
  ColumnMeasureSettings s;
  s.surface = surface;
  s.x_max = 0.6;
  const ParticleFrame whole = column(dimension);
  auto reference = make_column_measures(s);
  ASSERT_TRUE(reference->reduces());
  const FrameMeasures expected = reference->at_frame(whole);
  // Three parts, the last one empty (a rank whose brick holds no particle), cut across x in 2D
  // and across the depth in 3D (where each part spans less depth than the whole).
  const int axis = dimension == 3 ? 2 : 0;
  const double cuts[] = {0.0, dimension == 3 ? 0.005 : 0.07, 1.0, 2.0};
  constexpr int parts = 3;
  Table table(parts);
  std::vector<FrameMeasures> got(parts);
  std::vector<std::vector<Quantity>> summaries(parts);
  std::vector<std::thread> threads;
  for (int k = 0; k < parts; ++k)
    threads.emplace_back([&, k] {
      ThreadReduction ranks(table, k);
      auto m = make_column_measures(s);
      got[k] = m->at_frame(part_of(whole, axis, cuts[k], cuts[k + 1]), ranks);
      summaries[k] = m->summary();
    });
  for (auto& t : threads) t.join();
  for (int k = 0; k < parts; ++k) {
    expect_same_measures(expected.values, got[k].values, label);
    expect_same_measures(reference->summary(), summaries[k], label + " summary");
    ASSERT_EQ(got[k].surface.x.size(), expected.surface.x.size()) << label;
    for (std::size_t i = 0; i < expected.surface.x.size(); ++i)
      EXPECT_NEAR(got[k].surface.y[i], expected.surface.y[i], 1e-12)
          << label << " x " << expected.surface.x[i];
  }
}

TEST(RankReduction, ColumnMeasuresOfPartsEqualTheWholeFramesIn2D) {
  check_parts_agree(2, SurfaceDefinition::coarse_grained);
  check_parts_agree(2, SurfaceDefinition::bins);
}

TEST(RankReduction, ColumnMeasuresOfPartsEqualTheWholeFramesIn3D) {
  check_parts_agree(3, SurfaceDefinition::coarse_grained);
  check_parts_agree(3, SurfaceDefinition::bins);
}

TEST(RankReduction, TheDrumMeasuresAskForTheWholeFrame) {
  EXPECT_FALSE(make_drum_measures(DrumMeasureSettings{})->reduces());
}

}  // namespace
}  // namespace granflow

// The column's and the drum's measures of a frame split into parts, each measured on its own
// thread with the parts combined by reductions (as the ranks of an MPI run do), against the
// whole frame's.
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
  Gathered gather(std::span<const double> v) const override {
    t_.posted[part_].assign(v.begin(), v.end());
    t_.sync.arrive_and_wait();
    Gathered g;
    for (std::size_t p = 0; p < t_.posted.size(); ++p) {
      if (p == part_) g.own_first = g.values.size();
      g.values.insert(g.values.end(), t_.posted[p].begin(), t_.posted[p].end());
    }
    t_.sync.arrive_and_wait();
    return g;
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

/// Runs f(k, ranks) for the parts k = 0 … parts − 1 at once, each on its own thread with the
/// reduction over all of them.
template <class F>
void on_parts(int parts, F&& f) {
  Table table(parts);
  std::vector<std::thread> threads;
  for (int k = 0; k < parts; ++k)
    threads.emplace_back([&, k] {
      const ThreadReduction ranks(table, k);
      f(k, ranks);
    });
  for (auto& t : threads) t.join();
}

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
    if (std::isnan(whole[k].value)) {
      EXPECT_TRUE(std::isnan(part[k].value)) << label << ": " << whole[k].name;
      continue;
    }
    // The sums run in another order: round-off, nothing more.
    EXPECT_NEAR(part[k].value, whole[k].value, 1e-12 * (1.0 + std::abs(whole[k].value)))
        << label << ": " << whole[k].name;
  }
}

void expect_same_surface(const Profile& whole, const Profile& part, const std::string& label) {
  ASSERT_EQ(part.x.size(), whole.x.size()) << label;
  for (std::size_t i = 0; i < whole.x.size(); ++i)
    EXPECT_NEAR(part.y[i], whole.y[i], 1e-12) << label << " x " << whole.x[i];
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
  std::vector<FrameMeasures> got(parts);
  std::vector<std::vector<Quantity>> summaries(parts);
  on_parts(parts, [&](int k, const RankReduction& ranks) {
    auto m = make_column_measures(s);
    got[k] = m->at_frame(part_of(whole, axis, cuts[k], cuts[k + 1]), ranks);
    summaries[k] = m->summary();
  });
  for (int k = 0; k < parts; ++k) {
    expect_same_measures(expected.values, got[k].values, label);
    expect_same_measures(reference->summary(), summaries[k], label + " summary");
    expect_same_surface(expected.surface, got[k].surface, label);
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

/// A drum's bed in its lower left quarter; a grain at (0.004, top + 4 mm) that has only bed
/// grains of x < 0 near it (not in flight, though alone among the particles of x >= 0); and
/// one grain in flight on either side of x = 0. `k` moves the grains in flight between frames.
ParticleFrame drum_frame(int k) {
  ParticleFrame f;
  const double d = 0.004, radius = 0.125, top = -0.06;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const double x = -(i + 0.5) * d, y = top - (j + 0.5) * d;
      if (std::hypot(x, y) + 0.5 * d < radius) f.positions.push_back({x, y, 0.0});
    }
  f.positions.push_back({0.004, top - 0.5 * d + 0.004, 0.0});
  f.positions.push_back({0.03, 0.01 * k, 0.0});
  f.positions.push_back({-0.03, 0.02 - 0.01 * k, 0.0});
  f.extents.assign(f.size(), 0.5 * d);
  f.time = 0.1 * k;
  std::vector<double> v(3 * f.size());
  for (std::size_t p = 0; p < f.size(); ++p) {
    v[3 * p] = -2.0 * f.positions[p][1] + 0.01 * std::sin(static_cast<double>(p + k));
    v[3 * p + 1] = 2.0 * f.positions[p][0];
  }
  f.fields.push_back({"velocity", 3, v});
  return f;
}

TEST(RankReduction, DrumMeasuresOfPartsEqualTheWholeFrames) {
  DrumMeasureSettings s;
  s.angular_velocity = 2.0;
  s.equilibrium_window = 0.1;
  auto reference = make_drum_measures(s);
  ASSERT_TRUE(reference->reduces());
  std::vector<FrameMeasures> expected;
  for (int k = 0; k < 6; ++k) expected.push_back(reference->at_frame(drum_frame(k)));
  // Two grains in flight, the one beside the bed not: the case the parts must agree on.
  const double w = 0.002 * 0.002;
  const double total = w * static_cast<double>(drum_frame(0).size());
  for (const auto& m : expected)
    for (const auto& q : m.values)
      if (q.name == "airborne_fraction") {
        EXPECT_NEAR(q.value, 2.0 * w / total, 1e-15);
      }
  const double cuts[] = {-1.0, 0.0, 1.0, 2.0};
  constexpr int parts = 3;
  std::vector<std::vector<FrameMeasures>> got(parts);
  std::vector<std::vector<Quantity>> summaries(parts);
  on_parts(parts, [&](int k, const RankReduction& ranks) {
    auto m = make_drum_measures(s);
    for (int f = 0; f < 6; ++f)
      got[k].push_back(m->at_frame(part_of(drum_frame(f), 0, cuts[k], cuts[k + 1]), ranks));
    summaries[k] = m->summary();
  });
  for (int k = 0; k < parts; ++k) {
    for (int f = 0; f < 6; ++f) {
      const std::string label = "drum part " + std::to_string(k) + " frame " + std::to_string(f);
      expect_same_measures(expected[f].values, got[k][f].values, label);
      expect_same_surface(expected[f].surface, got[k][f].surface, label);
    }
    expect_same_measures(reference->summary(), summaries[k], "drum summary");
  }
}

}  // namespace
}  // namespace granflow

// The drum's flow regime on synthetic beds whose regime is known by construction: a ring on the
// wall, a bed turning with the drum under a flowing layer, the same with grains in flight, at
// rest while the wall turns, and resting between avalanches (docs/measures.md "Flow regime").
#include "granflow/analysis/drum_regime.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/analysis/measures.hpp"

namespace granflow {
namespace {

constexpr double kR = 0.125;
constexpr double kOmega = 2 * std::numbers::pi;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kGrain = 0.002;  // radius of the synthetic grains

enum class Motion { body, rest, flowing };

/// Sets each particle's velocity: solid-body rotation ω ẑ × r (body), zero (rest), or body
/// rotation with the particles within 3 grains of the top moving down the slope at 0.3 m/s.
void set_velocity(ParticleFrame& f, Motion motion, double angle_deg, double c) {
  Field v{"velocity", 3, std::vector<double>(3 * f.size(), 0.0)};
  const double t = std::tan(angle_deg * kDeg);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double x = f.positions[i][0], y = f.positions[i][1];
    if (motion == Motion::rest) continue;
    v.values[3 * i] = -kOmega * y;
    v.values[3 * i + 1] = kOmega * x;
    if (motion == Motion::flowing && y > t * x + c - 6 * kGrain) {
      v.values[3 * i] = -0.3 * std::cos(angle_deg * kDeg);
      v.values[3 * i + 1] = -0.3 * std::sin(angle_deg * kDeg);
    }
  }
  f.fields = {v};
}

/// A bed below the line y = tan(angle)·x + c on a square lattice of touching grains.
ParticleFrame bed(double angle_deg, double c, double time, Motion motion) {
  ParticleFrame f;
  f.time = time;
  const double t = std::tan(angle_deg * kDeg), s = 2 * kGrain;
  for (double y = -kR + kGrain; y < kR; y += s)
    for (double x = -kR + kGrain; x < kR; x += s)
      if (std::hypot(x, y) <= kR - kGrain && y + kGrain <= t * x + c)
        f.positions.push_back({x, y, 0.0});
  // A row touching the wall, where the wall carries the bed (the lattice's own edge is ragged).
  for (double a = 0; a < 2 * std::numbers::pi; a += 2 * kGrain / kR) {
    const double x = (kR - kGrain) * std::cos(a), y = (kR - kGrain) * std::sin(a);
    if (y + kGrain <= t * x + c) f.positions.push_back({x, y, 0.0});
  }
  f.extents.assign(f.size(), kGrain);
  set_velocity(f, motion, angle_deg, c);
  return f;
}

/// A ring of the fill's thickness on the wall, turning with it.
ParticleFrame ring(double time) {
  ParticleFrame f;
  f.time = time;
  const double t = kR * (1 - std::sqrt(1 - 0.2));
  for (double r = kR - kGrain; r > kR - t; r -= 2 * kGrain) {
    const int n = static_cast<int>(2 * std::numbers::pi * r / (2 * kGrain));
    for (int k = 0; k < n; ++k) {
      const double a = 2 * std::numbers::pi * k / n;
      f.positions.push_back({r * std::cos(a), r * std::sin(a), 0.0});
    }
  }
  f.extents.assign(f.size(), kGrain);
  set_velocity(f, Motion::body, 0.0, 0.0);
  return f;
}

DrumMeasureSettings settings() {
  DrumMeasureSettings s;
  s.bin_width = 0.004;
  s.radius = kR;
  s.angular_velocity = kOmega;
  s.fill_fraction = 0.2;
  s.equilibrium_window = 0.2;
  return s;
}

double get(const std::vector<Quantity>& q, const std::string& k) {
  for (const auto& x : q)
    if (x.name == k) return x.value;
  ADD_FAILURE() << "no " << k;
  return 0.0;
}

std::string label(const CaseMeasures& m, const std::string& k) {
  for (const auto& l : m.summary_labels())
    if (l.name == k) return l.text;
  return "";
}

TEST(DrumRegime, RingOnTheWallCentrifugesAndHasNoAngle) {
  const RegimeIndicators ind = regime_indicators(ring(0.0), {kR, kOmega, 0.2});
  EXPECT_TRUE(is_ring(ind));
  EXPECT_NEAR(ind.wall_band_fraction, 1.0, 1e-12);
  EXPECT_NEAR(ind.wall_coverage, 1.0, 1e-12);
  // Solid-body rotation: the bed's angular momentum is that of the rotation, exactly.
  EXPECT_NEAR(ind.corotation, 1.0, 1e-12);
  EXPECT_NEAR(ind.relative_speed, 0.0, 1e-12);
  EXPECT_EQ(ind.airborne_fraction, 0.0);
  // Half of a symmetric ring lies above the centre (the lattice's rounding: 2 %).
  EXPECT_NEAR(ind.above_centre_fraction, 0.5, 0.02);
  auto m = make_drum_measures(settings());
  for (int k = 0; k < 8; ++k) {
    const FrameMeasures fm = m->at_frame(ring(0.1 * k));
    EXPECT_TRUE(std::isnan(fm.values[0].value)) << "a ring has no angle";
  }
  const auto sum = m->summary();
  EXPECT_EQ(label(*m, "regime"), "centrifuging");
  EXPECT_NE(label(*m, "regime_note").find("no free surface"), std::string::npos);
  EXPECT_EQ(get(sum, "regime_code"), static_cast<double>(Regime::centrifuging));
  for (const char* k : {"dynamic_angle_deg", "dynamic_angle_std_deg", "surface_tilt_deg",
                        "surface_std_m", "area_m2"})
    EXPECT_TRUE(std::isnan(get(sum, k))) << k;
}

TEST(DrumRegime, FlowingBedWithAFlatSurfaceRolls) {
  auto m = make_drum_measures(settings());
  for (int k = 0; k < 8; ++k) m->at_frame(bed(30.0, -0.04, 0.1 * k, Motion::flowing));
  const auto sum = m->summary();
  EXPECT_EQ(label(*m, "regime"), "rolling") << label(*m, "regime_note");
  EXPECT_NEAR(get(sum, "dynamic_angle_deg"), 30.0, 1.0);
  // A straight surface: its bend is the lattice's staircase only (well under the 10° floor).
  EXPECT_LT(std::abs(get(sum, "surface_bend_deg")), 3.0);
  EXPECT_GT(get(sum, "corotation"), 0.1);
  EXPECT_FALSE(std::isnan(get(sum, "area_m2")));
}

TEST(DrumRegime, GrainsInFlightMakeItCataractAndStayOutOfTheSurface) {
  auto m = make_drum_measures(settings());
  for (int k = 0; k < 8; ++k) {
    ParticleFrame f = bed(30.0, -0.04, 0.1 * k, Motion::flowing);
    // 40 grains above the surface, on a circle 9.4 mm apart (gaps 5.4 mm, above the 4 mm of
    // one diameter), far from the bed and the wall: about 4 % of the material (the bed holds
    // about 1000 grains).
    const std::size_t n_bed = f.size();
    for (int i = 0; i < 40; ++i) {
      const double a = 2 * std::numbers::pi * i / 40.0;
      f.positions.push_back({0.06 * std::cos(a), 0.04 + 0.06 * std::sin(a), 0.0});
    }
    f.extents.assign(f.size(), kGrain);
    set_velocity(f, Motion::flowing, 30.0, -0.04);
    ASSERT_GT(f.size(), n_bed);
    m->at_frame(f);
  }
  const auto sum = m->summary();
  EXPECT_EQ(label(*m, "regime"), "cataracting") << label(*m, "regime_note");
  EXPECT_GT(get(sum, "airborne_fraction"), 0.02);
  // The flying grains sit above the bed; left out, the bed's angle is still the 30° of its top.
  EXPECT_NEAR(get(sum, "dynamic_angle_deg"), 30.0, 1.0);
}

TEST(DrumRegime, BedAtRestWhileTheWallTurnsSlips) {
  auto m = make_drum_measures(settings());
  for (int k = 0; k < 8; ++k) m->at_frame(bed(5.0, -0.06, 0.1 * k, Motion::rest));
  m->summary();
  EXPECT_EQ(label(*m, "regime"), "slipping") << label(*m, "regime_note");
}

TEST(DrumRegime, RestBetweenAvalanchesSlumps) {
  // Every third frame an avalanche (a flowing layer); in between the bed turns with the drum.
  auto m = make_drum_measures(settings());
  for (int k = 0; k < 12; ++k)
    m->at_frame(bed(30.0, -0.04, 0.1 * k, k % 3 == 0 ? Motion::flowing : Motion::body));
  const auto sum = m->summary();
  EXPECT_EQ(label(*m, "regime"), "slumping") << label(*m, "regime_note");
  EXPECT_GE(get(sum, "quiet_fraction"), 0.5);
}

TEST(DrumRegime, BendIsZeroForLinesAndParabolasAndMeasuresAnS) {
  std::vector<double> x, line, parabola, s;
  const double h = 0.1, tan40 = std::tan(40 * kDeg), k = 30.0;
  for (int i = 0; i <= 2000; ++i) {
    x.push_back(-h + h * i / 1000.0);
    line.push_back(tan40 * x.back() - 0.03);
    parabola.push_back(tan40 * x.back() + 3.0 * x.back() * x.back());
    s.push_back(tan40 * x.back() - k * x.back() * x.back() * x.back());
  }
  EXPECT_NEAR(surface_bend_deg(x, line, kOmega, 0.5), 0.0, 1e-9);
  // A parabola's least-squares slope over a symmetric range is its slope at the centre, as is
  // its chord's: no bend (sampling symmetric up to rounding).
  EXPECT_NEAR(surface_bend_deg(x, parabola, kOmega, 0.5), 0.0, 1e-6);
  // y = a x − k x³: the middle (|x| <= h/2) fits a − (3/5) k (h/2)², the chord over
  // |x| <= 0.9 h has a − k (0.9 h)²; discrete sampling of 1000 points a side: 0.01°.
  const double middle = std::atan(tan40 - 0.6 * k * 0.25 * h * h) / kDeg;
  const double chord = std::atan(tan40 - k * 0.81 * h * h) / kDeg;
  EXPECT_NEAR(surface_bend_deg(x, s, kOmega, 0.5), middle - chord, 0.01);
  EXPECT_GT(middle - chord, 5.0);
  EXPECT_TRUE(std::isnan(surface_bend_deg({0.0, 1.0}, {0.0, 1.0}, kOmega, 0.5)));
}

TEST(DrumRegime, ClassificationOrderAndNoRotation) {
  RegimeEvidence e;
  e.frames = 5;
  e.mean.corotation = 0.5;
  e.bend_threshold_deg = 10.0;
  e.surface_bend_deg = 12.0;
  EXPECT_EQ(classify_regime(e, kOmega).regime, Regime::cascading);
  e.surface_bend_deg = 2.0;
  EXPECT_EQ(classify_regime(e, kOmega).regime, Regime::rolling);
  EXPECT_EQ(classify_regime(e, 0.0).regime, Regime::none);
  e.mean.airborne_fraction = 0.05;
  e.quiet_fraction = 0.5;  // flight is tested before intermittency
  EXPECT_EQ(classify_regime(e, kOmega).regime, Regime::cataracting);
  EXPECT_FALSE(has_free_surface(Regime::centrifuging));
  EXPECT_TRUE(has_free_surface(Regime::cataracting));
}

}  // namespace
}  // namespace granflow

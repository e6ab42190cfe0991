// The drum's surface angle, area, equilibrium detection and statistics on synthetic particles
// with known answers (PHYSICS.md §4, docs/measures.md).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/analysis/drum_surface.hpp"
#include "granflow/analysis/measures.hpp"
#include "granflow/analysis/velocity_grid.hpp"

namespace granflow {
namespace {

constexpr double kR = 0.125;
constexpr double kDeg = std::numbers::pi / 180.0;

/// Material in the drum under the line y = tan(angle)·x + c for |x| <= x_half: a dense chain of
/// small disks on the line (spacing 0.1 mm, far below the 2 mm bins) and columns of them
/// beneath, hanging from the line (so that changing c shifts everything but the wall-clipped
/// bottom rigidly).
ParticleFrame tilted_fill(double angle_deg, double c, double time = 0.0, double x_half = kR) {
  const double r = 0.0005;
  ParticleFrame f;
  f.time = time;
  const double t = std::tan(angle_deg * kDeg);
  auto inside = [&](double x, double y) { return x * x + y * y <= (kR - r) * (kR - r); };
  for (int i = 0; - x_half + 1e-4 * i <= x_half; ++i) {
    const double x = -x_half + 1e-4 * i, y = t * x + c - r;
    if (inside(x, y)) f.positions.push_back({x, y, 0.0});
  }
  for (int i = 0; - x_half + 2 * r * i <= x_half; ++i) {
    const double x = -x_half + 2 * r * i;
    for (double y = t * x + c - 3 * r; y > -kR; y -= 2 * r)
      if (inside(x, y)) f.positions.push_back({x, y, 0.0});
  }
  f.extents.assign(f.size(), r);
  Field v{"velocity", 3, std::vector<double>(3 * f.size(), 0.0)};
  for (std::size_t i = 0; i < f.size(); ++i) v.values[3 * i] = 0.1;  // uniform 0.1 m/s in x
  f.fields.push_back(v);
  return f;
}

TEST(DrumAngle, TiltedLineGivesItsAngleWithTheDocumentedSign) {
  // Top in a bin: the chain's highest point, at the bin's right end (rising line), a constant
  // offset that leaves the slope exact up to the chain spacing: tolerance 0.2°.
  const Profile s = drum_surface(tilted_fill(30.0, -0.05), 0.002, kR);
  EXPECT_NEAR(dynamic_angle_deg(s, 2 * std::numbers::pi, 0.5), 30.0, 0.2);
  // Clockwise drum: material goes up on the left, so this surface is a negative angle.
  EXPECT_NEAR(dynamic_angle_deg(s, -2 * std::numbers::pi, 0.5), -30.0, 0.2);
  const Profile s2 = drum_surface(tilted_fill(-20.0, -0.06), 0.002, kR);
  EXPECT_NEAR(dynamic_angle_deg(s2, -1.0, 0.5), 20.0, 0.2);
}

TEST(DrumAngle, FitLineIsExactOnALine) {
  const LineFit f = fit_line({0.0, 1.0, 2.0, 3.0}, {1.0, 3.0, 5.0, 7.0});
  EXPECT_NEAR(f.slope, 2.0, 1e-12);
  EXPECT_NEAR(f.intercept, 1.0, 1e-12);
  EXPECT_EQ(fit_line({1.0}, {1.0}).points, 0);
  EXPECT_TRUE(std::isnan(dynamic_angle_deg(Profile{}, 1.0, 0.5)));
}

TEST(DrumArea, FlatFillIsTheCircularSegment) {
  // Surface flat at y = h (h < 0): the segment below has area R² acos(−h/R) − (−h)√(R² − h²).
  // Midpoint rule on 1 mm bins; the edge bins (where the wall rises steeply) bound the error by
  // about 2 bins × the local height: tolerance 0.5 %.
  const double h = -0.06, w = 0.001;
  Profile s;
  const double half = std::sqrt(kR * kR - h * h);
  for (double x = -kR + w / 2; x < kR; x += w)
    if (std::abs(x) < half) {
      s.x.push_back(x);
      s.y.push_back(h);
    }
  const double exact = kR * kR * std::acos(-h / kR) + h * std::sqrt(kR * kR - h * h);
  EXPECT_NEAR(drum_area(s, kR, w), exact, 5e-3 * exact);
}

TEST(Equilibrium, StepIsDetectedAtTheStep) {
  // 0 until t = 2 s, then 20°: the first window that sees only 20° starts at t = 2.
  std::vector<double> t, v;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.05 * k);
    v.push_back(t.back() < 2.0 - 1e-9 ? 0.0 : 20.0);
  }
  const auto te = equilibrium_time(t, v, 0.5, 1.0);
  ASSERT_TRUE(te.has_value());
  EXPECT_NEAR(*te, 2.0, 1e-12);
}

TEST(Equilibrium, RelaxationWithNoiseSettlesWhereTheWindowSpanFitsTheTolerance) {
  // 30 (1 − e^{−t/0.5}) + 0.3 sin(7t): in a 0.5 s window the relaxation spans
  // 30 e^{−t/τ}(1 − e^{−1}) ≈ 19 e^{−t/τ}; it fits ±1° (with the ±0.3 noise) once
  // e^{−t/τ} ≲ 0.07, t ≈ 1.3 s. Bracket [1.0, 2.0] s.
  std::vector<double> t, v;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.05 * k);
    v.push_back(30.0 * (1.0 - std::exp(-t.back() / 0.5)) + 0.3 * std::sin(7.0 * t.back()));
  }
  const auto te = equilibrium_time(t, v, 0.5, 1.0);
  ASSERT_TRUE(te.has_value());
  EXPECT_GE(*te, 1.0);
  EXPECT_LE(*te, 2.0);
}

TEST(Equilibrium, RampNeverSettles) {
  std::vector<double> t, v;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.05 * k);
    v.push_back(10.0 * t.back());  // 5° per window: never within ±1°
  }
  EXPECT_FALSE(equilibrium_time(t, v, 0.5, 1.0).has_value());
  EXPECT_FALSE(equilibrium_time({0.0, 0.1}, {1.0, 1.0}, 0.5, 1.0).has_value());  // too short
}

TEST(Equilibrium, NoisyPlateauIsNotMistakenForDrift) {
  // A rise to 30° by t = 0.3 s, then 30° plus deterministic pseudo-random noise of standard
  // deviation 4° (a coarse DEM run's angle scatters so). The window means scatter by
  // 4/√11 ≈ 1.2°, which the σ_w/√n allowance accepts, so equilibrium is found by 1.0 s. The
  // same allowance (2° + 2·4/√11 ≈ 4.4°) admits a window that still holds the end of the rise
  // (the one from 0.1 s has mean ≈ 27° against the plateau's 30°): detection may precede the
  // plateau by up to about half a window, hence the bracket [0.05, 1.0] s.
  std::vector<double> t, v;
  unsigned state = 12345;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.05 * k);
    state = state * 1103515245u + 12345u;
    const double u = ((state >> 8) & 0xffff) / 65535.0 * 2.0 - 1.0;  // uniform in [−1, 1]
    v.push_back(t.back() < 0.3 ? 100.0 * t.back() : 30.0 + 4.0 * std::sqrt(3.0) * u);
  }
  const auto te = equilibrium_time(t, v, 0.5, 2.0);
  ASSERT_TRUE(te.has_value());
  EXPECT_GE(*te, 0.05);
  EXPECT_LE(*te, 1.0);
}

TEST(DrumMeasures, SummaryAveragesAfterEquilibriumAndGivesTheBand) {
  // Six frames of the same 30° surface shifted by −δ, 0, +δ, −δ, 0, +δ: every bin's sample
  // standard deviation is δ √(4/5) (four deviations of δ over n − 1 = 5), hence
  // surface_std_m = δ √0.8 (rounding only); the angle is 30° (±0.2°).
  const double delta = 0.002;
  DrumMeasureSettings s;
  s.bin_width = 0.002;
  s.radius = kR;
  s.angular_velocity = 2 * std::numbers::pi;
  s.equilibrium_window = 0.2;
  auto m = make_drum_measures(s);
  for (int k = 0; k < 6; ++k) {
    const FrameMeasures fm =
        m->at_frame(tilted_fill(30.0, -0.05 + (k % 3 - 1) * delta, 0.1 * k, 0.08));
    EXPECT_EQ(fm.values.front().name, "dynamic_angle_deg");
  }
  const auto sum = m->summary();
  auto get = [&](const std::string& k) {
    for (const auto& q : sum)
      if (q.name == k) return q.value;
    ADD_FAILURE() << "no " << k;
    return 0.0;
  };
  EXPECT_NEAR(get("dynamic_angle_deg"), 30.0, 0.2);
  EXPECT_NEAR(get("equilibrium_time_s"), 0.0, 1e-12);
  EXPECT_EQ(get("equilibrium_reached"), 1.0);
  // The material spans |x| <= 0.08 m, clear of the wall, so the same bins are occupied in every
  // frame and each bin's top shifts by exactly δ: tolerance 1e-9 m (rounding).
  EXPECT_NEAR(get("surface_std_m"), delta * std::sqrt(0.8), 1e-9);
  EXPECT_GT(get("area_m2"), 0.0);
  const auto files = m->files();
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].name, "drum_surface_mean.csv");
  EXPECT_NE(files[1].contents.find("x_m,y_m,count,vx_m_s,vy_m_s,speed_m_s"), std::string::npos);
}

TEST(VelocityGrid, CellMeansOfAUniformField) {
  // Every particle moves at (0.1, 0): every occupied cell's mean is exactly that.
  VelocityGrid g(-kR, kR, -kR, kR, 0.01);
  g.add(tilted_fill(0.0, -0.05));
  const std::string csv = velocity_grid_csv(g);
  EXPECT_NE(csv.find(",0.1,0,0.1\n"), std::string::npos);
  EXPECT_EQ(g.nx, 25);
  long total = 0;
  for (long c : g.count) total += c;
  EXPECT_GT(total, 1000);
}

}  // namespace
}  // namespace granflow

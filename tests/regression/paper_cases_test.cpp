// Coarse versions of the paper's two cases with both methods, end to end through the command
// line, checked against physical bounds. Coarse means: DEM diameters x3 (~700 rods),
// SPH 20 particles across the column; full resolution is in bench/ and docs/validation.md.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../support/run_granflow.hpp"

namespace granflow::test {
namespace {

namespace fs = std::filesystem;

/// The run's summary.json, with the measures of its first output time (t = 0, measures.csv's
/// first row) added as "initial".
nlohmann::json run_case(const std::string& name, const std::string& args) {
  const fs::path dir = fresh_dir(name);
  const auto r = granflow("run " + args + " --quiet --threads 2 --out " + (dir / "run").string());
  EXPECT_EQ(r.code, 0) << r.output;
  std::ifstream in(dir / "run" / "summary.json");
  if (!in) return {};
  nlohmann::json s = nlohmann::json::parse(in);
  std::ifstream csv(dir / "run" / "measures.csv");
  std::string header, first;
  if (std::getline(csv, header) && std::getline(csv, first)) {
    std::stringstream h(header), v(first);
    std::string key, value;
    while (std::getline(h, key, ',') && std::getline(v, value, ','))
      s["initial"][key] = std::strtod(value.c_str(), nullptr);
  }
  return s;
}

double measure(const nlohmann::json& s, const char* key) {
  if (!s.contains("measures") || !s["measures"].contains(key) || !s["measures"][key].is_number())
    return std::nan("");
  return s["measures"][key].get<double>();
}

// Column collapse, a = H/W = 0.5 (PHYSICS.md §3): the column starts 0.10 m tall (its deposit
// area at t = 0 over its width), the top at the wall stays (the experiment's final height at the
// wall is the initial one), the toe runs out past the gate (x = 0.20 m) and stops before the
// floor's end (0.60 m), and the deposit keeps its area.
void expect_column_bounds(const nlohmann::json& s, double grain, double area_tolerance) {
  const double h_wall = measure(s, "height_at_wall_m");
  const double runout = measure(s, "runout_m");
  const double area = measure(s, "deposit_area_m2");
  ASSERT_TRUE(s.contains("initial"));
  const double h_wall_0 = s["initial"].value("height_at_wall_m", std::nan(""));
  const double area_0 = s["initial"].value("deposit_area_m2", std::nan(""));
  // The column's mean height, and the top at the wall from t = 0 to the end, within one
  // coarse grain (DEM) or particle spacing (SPH).
  EXPECT_NEAR(area_0 / 0.2, 0.10, grain) << "the column's height at t = 0";
  EXPECT_NEAR(h_wall, h_wall_0, grain) << "height at the wall, end vs t = 0";
  EXPECT_GT(runout, 0.20 + 2 * grain) << "the toe must move past the gate";
  EXPECT_LT(runout, 0.60) << "the toe must stop on the floor";
  EXPECT_NEAR(area, 0.02, area_tolerance * 0.02) << "deposit area vs the initial 200 cm^2";
}

TEST(PaperCases, ColumnCollapseDem) {
  const auto s =
      run_case("reg_column_dem", case_file("column_collapse_dem.toml") +
                                     " --set dem.diameter_scale=3 --set dem.time_step=4e-5");
  EXPECT_EQ(s.value("method", ""), "dem");
  // Coarse grains are 4.8-9 mm; the deposit's area is the area under the surface, which with
  // 9 mm grains and a solid fraction < 1 may differ by 15 % from the initial rectangle.
  expect_column_bounds(s, 0.009, 0.15);
}

TEST(PaperCases, ColumnCollapseSphPsiZeroKeepsItsArea) {
  // ψ = 0: no dilatancy, so the deposit's area stays within a few percent of the initial one
  // (the paper's Table 4: 193.93 cm² vs 200 cm², -3 %).
  const auto s = run_case("reg_column_sph", case_file("column_collapse_sph.toml") +
                                                " --set sph.particles_across_width=20"
                                                " --set material.dilatancy_angle=0");
  EXPECT_EQ(s.value("method", ""), "sph");
  expect_column_bounds(s, 0.01, 0.06);
}

TEST(PaperCases, ColumnCollapseSphDilatancyGrowsTheDeposit) {
  // The paper's point about ψ: a larger dilatancy angle gives a larger deposit area (Table 4).
  const auto s0 = run_case("reg_column_sph_psi0", case_file("column_collapse_sph.toml") +
                                                      " --set sph.particles_across_width=20"
                                                      " --set material.dilatancy_angle=0");
  const auto s20 = run_case("reg_column_sph_psi20", case_file("column_collapse_sph.toml") +
                                                        " --set sph.particles_across_width=20"
                                                        " --set material.dilatancy_angle=20");
  EXPECT_GT(measure(s20, "deposit_area_m2"), measure(s0, "deposit_area_m2"));
}

// Drum rotating counter-clockwise: the wall at the bottom moves towards +x, so the material is
// carried up on the right and the surface rises towards +x (positive lab tilt).
void expect_drum_bounds(const nlohmann::json& s) {
  const double tilt = measure(s, "surface_tilt_deg");
  EXPECT_GT(tilt, 5.0) << "the surface must tilt in the rotation direction";
  EXPECT_LT(tilt, 60.0);
  EXPECT_GT(measure(s, "dynamic_angle_deg"), 5.0);
  // Area per unit depth near the fill: 1/5 of pi R^2 = 98 cm², within 30 % (a coarse fill
  // and a dilated flowing layer).
  EXPECT_NEAR(measure(s, "area_m2"), 0.2 * M_PI * 0.125 * 0.125, 0.3 * 0.2 * M_PI * 0.125 * 0.125);
}

TEST(PaperCases, DrumDem) {
  const auto s =
      run_case("reg_drum_dem",
               case_file("drum_dem.toml") +
                   " --set dem.diameter_scale=3 --set dem.time_step=4e-5 --set case.end_time=2");
  expect_drum_bounds(s);
}

// SPH drum at the paper's speed and psi = 5 deg, 400 particles, 2 s (about 12 s on one core).
// It passes since the crack closure and the dilatancy cut-off (docs/sph.md "Rotating drum"):
// measured tilt 32.8 deg, area 118.8 cm² (the coarse DEM drum above: 34.5 deg, 110.8 cm²).
TEST(PaperCases, DrumSph) {
  const auto s =
      run_case("reg_drum_sph",
               case_file("drum_sph.toml") + " --set sph.drum_particles=400 --set case.end_time=2");
  expect_drum_bounds(s);
}

}  // namespace
}  // namespace granflow::test

// `granflow sweep` and `granflow calibrate` on a coarse SPH column: folders, tables, the
// calibration log, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "../support/run_granflow.hpp"

namespace granflow::test {
namespace {

namespace fs = std::filesystem;

const std::string kCoarse = case_file("column_collapse_sph.toml") +
                            " --set sph.particles_across_width=16 --set case.end_time=0.4"
                            " --set output.interval=0.1";

int count_lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(Sweep, OneRunFolderPerValueAndATable) {
  const fs::path dir = fresh_dir("sweep") / "psi";
  const auto r = granflow("sweep " + kCoarse + " --vary material.dilatancy_angle=0,10 --out " +
                          dir.string() + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* run : {"material.dilatancy_angle=0", "material.dilatancy_angle=10"})
    EXPECT_TRUE(fs::exists(dir / run / "summary.json")) << run;
  const std::string csv = read_file(dir / "table.csv");
  EXPECT_EQ(count_lines(csv), 3) << csv;  // header + 2 runs
  EXPECT_NE(csv.find("deposit_area_m2"), std::string::npos) << csv;
  // The paper's SPH ψ study (Table 4: 193.93 cm² at ψ = 0, 224.78 cm² at 10°) is shown beside
  // the runs, in the table's unit (m²).
  const std::string md = read_file(dir / "table.md");
  EXPECT_NE(md.find("0.01939"), std::string::npos) << md;
  EXPECT_NE(md.find("0.02248"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir / "sweep.json"));
}

TEST(Sweep, BadValuesStopBeforeAnyRun) {
  const fs::path dir = fresh_dir("sweep_bad") / "s";
  const auto r =
      granflow("sweep " + kCoarse + " --vary material.dilatancy_angle=0,95 --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("material.dilatancy_angle = 95"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "material.dilatancy_angle=0" / "summary.json"));
  EXPECT_EQ(granflow("sweep " + kCoarse + " --vary material.dilatancy_angle=a,b").code, 2);
}

TEST(Calibrate, FindsTheColumnHeightThatReproducesAHeightAtTheWall) {
  // A target made by the model itself at H = 0.09 m, found back by Brent over [0.06, 0.12] m.
  // Early in the collapse the top at the wall is the initial height (a smooth, monotone
  // objective), so the calibration must land within 2 mm of 0.09 m.
  const fs::path root = fresh_dir("calibrate");
  const std::string args = case_file("column_collapse_sph.toml") +
                           " --set sph.particles_across_width=16 --set case.end_time=0.02"
                           " --set output.interval=0.01";
  const auto ref = granflow("run " + args + " --set column.height=0.09 --quiet --out " +
                            (root / "reference").string());
  ASSERT_EQ(ref.code, 0) << ref.output;
  std::ifstream in(root / "reference" / "summary.json");
  const double target = nlohmann::json::parse(in)["measures"]["height_at_wall_m"].get<double>();
  const auto r =
      granflow("calibrate " + args + " --fit column.height=0.06..0.12" +
               " --target height_at_wall_m=" + std::to_string(target) +
               " --max-evals 12 --xtol 0.0005 --threads 1 --out " + (root / "fit").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream cj(root / "fit" / "calibration.json");
  const auto j = nlohmann::json::parse(cj);
  EXPECT_NEAR(j["best_value"].get<double>(), 0.09, 0.002) << j.dump(2);
  EXPECT_LE(j["evaluations"].get<int>(), 12);
  const std::string log = read_file(root / "fit" / "calibration.csv");
  EXPECT_EQ(count_lines(log), j["evaluations"].get<int>() + 1) << log;
}

TEST(Calibrate, BadFitArgumentIsBadInput) {
  EXPECT_EQ(granflow("calibrate " + kCoarse + " --fit material.friction_angle=35..15" +
                     " --target runout_m=0.4")
                .code,
            2);
  EXPECT_EQ(granflow("calibrate " + kCoarse + " --fit nokey=1..2 --target runout_m=0.4").code, 2);
  EXPECT_EQ(granflow("calibrate " + kCoarse + " --fit material.friction_angle=15..35").code, 2);
}

}  // namespace
}  // namespace granflow::test

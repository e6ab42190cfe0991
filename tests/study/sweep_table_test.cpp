// The sweep table: columns, the paper's figures beside our measures, files and summaries.
#include "granflow/study/sweep_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "granflow/core/error.hpp"
#include "granflow/study/paper_numbers.hpp"

namespace granflow {
namespace {

std::vector<SweepRow> dem_rows() {
  return {
      {"dem.rolling_friction=0",
       {{"dem.rolling_friction", 0.0}},
       {{"runout_m", 0.45, "m", ""}, {"discrepancy_cm2", 30.5, "cm^2", ""}}},
      {"dem.rolling_friction=0.05",
       {{"dem.rolling_friction", 0.05}},
       {{"runout_m", 0.41, "m", ""}, {"discrepancy_cm2", 21.0, "cm^2", ""}}},
      {"dem.rolling_friction=0.3",
       {{"dem.rolling_friction", 0.3}},
       {{"runout_m", 0.35, "m", ""}, {"discrepancy_cm2", 29.0, "cm^2", ""}}},
  };
}

TEST(PaperNumbers, TablesOfThePaper) {
  // PHYSICS.md §3: Table 3 μ_r = 0.05 → 20.60 cm²; Table 4 ψ = 5° → 214.61 cm², 18.4 cm²;
  // Table 5 ψ = 10° → 7078.40 mm².
  auto f = paper_figures("column_collapse", "dem", {{"dem.rolling_friction", 0.05}});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].measure, "discrepancy_cm2");
  EXPECT_DOUBLE_EQ(f[0].value, 20.60);
  f = paper_figures("column_collapse", "sph", {{"material.dilatancy_angle", 5.0}});
  ASSERT_EQ(f.size(), 2u);
  EXPECT_DOUBLE_EQ(f[0].value, 214.61e-4);
  EXPECT_DOUBLE_EQ(f[1].value, 18.4);
  f = paper_figures("drum", "sph", {{"material.dilatancy_angle", 10.0}});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_DOUBLE_EQ(f[0].value, 7078.40e-6);
  // Off the paper's fixed e = 0.12, Table 3 does not apply; nor at a value it lacks.
  EXPECT_TRUE(paper_figures("column_collapse", "dem",
                            {{"dem.rolling_friction", 0.05}, {"dem.restitution", 0.5}})
                  .empty());
  EXPECT_TRUE(paper_figures("column_collapse", "dem", {{"dem.rolling_friction", 0.3}}).empty());
  EXPECT_TRUE(paper_figures("column_collapse", "dem",
                            {{"dem.rolling_friction", 0.05}, {"dem.friction", 0.5}})
                  .empty());
  EXPECT_EQ(experiment_facts("column_collapse").size(), 2u);
}

TEST(SweepTable, CsvHasThePaperColumnBesideTheMeasure) {
  const std::string csv = sweep_table_csv(dem_rows(), {"column_collapse", "dem"});
  std::istringstream in(csv);
  std::string header, r0, r1, r2;
  std::getline(in, header);
  std::getline(in, r0);
  std::getline(in, r1);
  std::getline(in, r2);
  EXPECT_EQ(header, "run,dem.rolling_friction,runout_m,discrepancy_cm2,paper_discrepancy_cm2");
  EXPECT_EQ(r0, "dem.rolling_friction=0,0,0.45,30.5,28.17");
  EXPECT_EQ(r1, "dem.rolling_friction=0.05,0.05,0.41,21,20.6");
  EXPECT_EQ(r2, "dem.rolling_friction=0.3,0.3,0.35,29,");  // no paper figure at 0.3
}

TEST(SweepTable, BaseCaseOffThePapersFixedValuesHasNoPaperColumn) {
  // The base case has e = 0.5: Table 3 (e = 0.12) does not apply to any row.
  SweepTableInfo info{"column_collapse", "dem", {{"dem.restitution", 0.5}}};
  const std::string csv = sweep_table_csv(dem_rows(), info);
  EXPECT_EQ(csv.find("paper_"), std::string::npos) << csv;
}

TEST(SweepTable, MarkdownHasUnitsSourcesAndFacts) {
  const std::string md = sweep_table_markdown(dem_rows(), {"column_collapse", "dem"});
  EXPECT_NE(md.find("| run | dem.rolling_friction | runout_m [m] | discrepancy_cm2 [cm^2] | "
                    "paper discrepancy_cm2 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 28.17 |"), std::string::npos);
  EXPECT_NE(md.find("paper Table 3"), std::string::npos);
  EXPECT_NE(md.find("runout_m = 0.42"), std::string::npos);
}

TEST(SweepTable, WritesFilesAndReadsSummaries) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("granflow_sweep_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_sweep_tables(dir, dem_rows(), {"column_collapse", "dem"});
  EXPECT_GT(std::filesystem::file_size(dir / "table.csv"), 50u);
  EXPECT_GT(std::filesystem::file_size(dir / "table.md"), 100u);
  std::ofstream(dir / "summary.json")
      << R"({"method":"sph","case":"drum","measures":{"area_m2":0.0061,)"
      << R"("dynamic_angle_deg":{"value":31.5,"unit":"deg"},"equilibrium_time_s":null}})";
  const RunSummary s = read_run_summary(dir / "summary.json");
  EXPECT_EQ(s.method, "sph");
  EXPECT_EQ(s.case_type, "drum");
  ASSERT_EQ(s.measures.size(), 3u);
  for (const auto& q : s.measures) {
    if (q.name == "area_m2") {
      EXPECT_DOUBLE_EQ(q.value, 0.0061);
    } else if (q.name == "dynamic_angle_deg") {
      EXPECT_EQ(q.unit, "deg");
    } else {
      EXPECT_TRUE(std::isnan(q.value));  // null
    }
  }
  std::ofstream(dir / "bad.json") << "{ not json";
  EXPECT_THROW(read_run_summary(dir / "bad.json"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace granflow

// The command line as a user meets it: exit codes and messages for bad input, --version,
// the generated config reference kept in step with docs/config.md, and the paper's numbers as
// the report reads them.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "../support/run_granflow.hpp"
#include "granflow/study/paper_numbers.hpp"

namespace {

namespace fs = std::filesystem;
using granflow::test::granflow;
using Result = granflow::test::CommandResult;

fs::path write_case(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "granflow_cli_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

void expect_contains(const std::string& haystack, const std::string& needle) {
  EXPECT_NE(haystack.find(needle), std::string::npos) << "missing '" << needle << "' in:\n"
                                                      << haystack;
}

TEST(Cli, VersionAndHelp) {
  const Result v = granflow("--version");
  EXPECT_EQ(v.code, 0);
  expect_contains(v.output, "granflow ");
  expect_contains(v.output, "MPI ");  // on or off: the build's domain decomposition
  for (const char* sub :
       {"run", "check", "sweep", "calibrate", "report", "config-reference", "paper-numbers"}) {
    const Result h = granflow(std::string(sub) + " --help");
    EXPECT_EQ(h.code, 0) << sub;
    expect_contains(h.output, "Usage");
  }
}

TEST(Cli, UnknownSubcommandOrOptionIsBadInput) {
  EXPECT_EQ(granflow("frobnicate").code, 2);
  EXPECT_EQ(granflow("run --no-such-option").code, 2);
}

TEST(Cli, CheckRejectsAnUnknownKey) {
  const fs::path p =
      write_case("unknown.toml", "[case]\nmethod = \"dem\"\n[dem]\nfrictoin = 0.4\n");
  const Result r = granflow("check " + p.string());
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, p.string() + ":4");
  expect_contains(r.output, "dem.frictoin");
  expect_contains(r.output, "unknown key");
}

TEST(Cli, CheckRejectsAStringWhereANumberBelongs) {
  const fs::path p = write_case("string.toml", "[column]\nwidth = \"wide\"\n");
  const Result r = granflow("check " + p.string());
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, p.string() + ":2");
  expect_contains(r.output, "column.width");
  expect_contains(r.output, "expected a number");
  expect_contains(r.output, "allowed: a number > 0");
}

TEST(Cli, CheckRejectsANegativeYoungsModulus) {
  const fs::path p = write_case("negative_e.toml", "[material]\nyoungs_modulus = -1e6\n");
  const Result r = granflow("check " + p.string());
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, p.string() + ":2");
  expect_contains(r.output, "material.youngs_modulus = -1000000");
  expect_contains(r.output, "allowed: a number > 0");
}

TEST(Cli, CheckRejectsAPoissonRatioOfOneHalf) {
  const fs::path p = write_case("nu.toml", "[material]\n# incompressible\npoisson_ratio = 0.5\n");
  const Result r = granflow("check " + p.string());
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, p.string() + ":3");
  expect_contains(r.output, "material.poisson_ratio = 0.5");
  expect_contains(r.output, "allowed: a number in (-1, 0.5)");
}

TEST(Cli, SphFixedTimeStepAboveTheCflLimitIsBadInput) {
  // The shipped SPH column: h = 1.2 Δx = 4.7 mm, c = √(E/ρ) = 53 m/s, cfl 0.2: the limit at rest
  // is 1.78e-5 s. 1e-4 s is five times that (it blew up at step 5); 1e-5 s is within it.
  using granflow::test::case_file;
  const std::string sph = case_file("column_collapse_sph.toml");
  const std::string out = (fs::temp_directory_path() / "granflow_cli_test" / "sph_dt").string();
  const std::vector<std::string> commands = {
      "check " + sph, "run " + sph + " --quiet --set case.end_time=1e-3 --out " + out};
  for (const std::string& cmd : commands) {
    const Result r = granflow(cmd + " --set sph.time_step=1e-4");
    EXPECT_EQ(r.code, 2) << cmd << ":\n" << r.output;
    expect_contains(r.output, "sph.time_step = 0.0001");
    expect_contains(r.output, "CFL limit at rest 1.776e-05 s");
    expect_contains(r.output, "sph.accept_time_step = true");
  }
  EXPECT_EQ(
      granflow("check " + sph + " --set sph.time_step=1e-4 --set sph.accept_time_step=true").code,
      0);
  EXPECT_EQ(granflow("check " + sph + " --set sph.time_step=1e-5").code, 0);
}

TEST(Cli, BadOverrideIsBadInput) {
  const Result r = granflow("check " + std::string(GRANFLOW_SOURCE_DIR) +
                            "/cases/column_collapse_sph.toml --set material.friction_angle=95");
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, "--set");
  expect_contains(r.output, "material.friction_angle = 95");
  expect_contains(r.output, "[0, 90)");
}

TEST(Cli, MissingCaseFileIsBadInput) {
  const Result r = granflow("check /no/such/case.toml");
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, "/no/such/case.toml");
}

TEST(Cli, ConfigReferenceMatchesDocs) {
  const Result r = granflow("config-reference");
  ASSERT_EQ(r.code, 0);
  std::ifstream in(std::string(GRANFLOW_SOURCE_DIR) + "/docs/config.md");
  std::stringstream docs;
  docs << in.rdbuf();
  EXPECT_EQ(r.output, docs.str())
      << "docs/config.md is out of date: run build/granflow config-reference > docs/config.md";
}

// scripts/report.py takes the paper's numbers from `granflow paper-numbers`: every entry must
// be what paper_figures() gives for its parameter, the fixed parameters must switch the table
// off, and the experiment's facts must be experiment_facts().
TEST(Cli, PaperNumbersJsonMatchesTheTable) {
  const Result r = granflow("paper-numbers");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["entries"].size(), 16u);  // Table 3: 4, Table 4: 8, Table 5: 4
  for (const auto& e : j["entries"]) {
    const std::string key = "x." + e["key"].get<std::string>();
    const auto figures =
        granflow::paper_figures(e["case"], e["method"], {{key, e["param"].get<double>()}});
    const auto same = [&](const granflow::PaperFigure& f) {
      return f.measure == e["measure"] && f.value == e["value"].get<double>() &&
             f.source == e["source"];
    };
    EXPECT_EQ(std::count_if(figures.begin(), figures.end(), same), 1) << e.dump();
  }
  ASSERT_FALSE(j["fixed"].empty());
  for (const auto& f : j["fixed"]) {
    // Table 3 at μ_r = 0.05 applies, unless a parameter the paper held fixed is off its value.
    const std::pair<std::string, double> study{"dem.rolling_friction", 0.05};
    const std::pair<std::string, double> off{"dem." + f["key"].get<std::string>(),
                                             f["value"].get<double>() + 0.1};
    EXPECT_FALSE(granflow::paper_figures("column_collapse", f["method"], {study}).empty());
    EXPECT_TRUE(granflow::paper_figures("column_collapse", f["method"], {study, off}).empty())
        << f.dump();
  }
  for (const char* c : {"column_collapse", "drum"}) {
    const auto facts = granflow::experiment_facts(c);
    ASSERT_EQ(j["experiment"][c].size(), facts.size()) << c;
    for (std::size_t i = 0; i < facts.size(); ++i) {
      EXPECT_EQ(j["experiment"][c][i]["measure"], facts[i].measure);
      EXPECT_EQ(j["experiment"][c][i]["value"].get<double>(), facts[i].value);
      EXPECT_EQ(j["experiment"][c][i]["source"], facts[i].source);
    }
  }
}

TEST(Cli, ShippedCasesAreValid) {
  for (const char* c :
       {"column_collapse_dem", "column_collapse_sph", "drum_dem", "drum_sph", "drum_dem_rods"}) {
    // check builds the scene, so use a coarse resolution to keep the test fast.
    const std::string coarse = std::string(c).find("dem") != std::string::npos
                                   ? " --set dem.diameter_scale=3"
                                   : " --set sph.particles_across_width=20";
    const Result r =
        granflow("check " + std::string(GRANFLOW_SOURCE_DIR) + "/cases/" + c + ".toml" + coarse);
    EXPECT_EQ(r.code, 0) << c << ":\n" << r.output;
    expect_contains(r.output, "particles");
    expect_contains(r.output, "time step");
  }
}

}  // namespace

namespace {

// The corpus of malformed case files (tests/malformed_cases/, also the fuzzer's seed corpus):
// each is refused with exit 2 and an error message naming the file.
TEST(Cli, EveryMalformedCaseIsRefusedWithAMessage) {
  const fs::path dir = fs::path(GRANFLOW_SOURCE_DIR) / "tests" / "malformed_cases";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    const Result r = granflow("check " + entry.path().string());
    EXPECT_EQ(r.code, 2) << entry.path() << ":\n" << r.output;
    EXPECT_NE(r.output.find("granflow: error: " + entry.path().string()), std::string::npos)
        << entry.path() << ":\n"
        << r.output;
  }
  EXPECT_GE(files, 10);
}

TEST(Cli, CheckRefusesGrainsTooSoftForTheirBed) {
  // A 0.4 m column of the paper's rods (E = 5.84 MPa) presses its 1.6 mm grains into the floor
  // by an estimated 42 % of their diameter, beyond dem.max_overlap = 0.4 (docs/dem.md Grain
  // stiffness): refused before packing, naming the modulus that would do.
  using granflow::test::case_file;
  const Result r = granflow("check " + case_file("column_collapse_dem.toml") +
                            " --set column.height=0.4 --set column.width=0.1");
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, "material.youngs_modulus");
  expect_contains(r.output, "dem.max_overlap = 0.4");
  expect_contains(r.output, "dem.accept_overlap = true");
}

TEST(Cli, CheckRefusesShapesItCannotRun) {
  // Shaped grains run on half lists; blockiness below 2 is not convex.
  using granflow::test::case_file;
  const std::string rods = case_file("column_collapse_dem_rods_2d.toml");
  Result r = granflow("check " + rods + " --set dem.neighbor_list=full");
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, "dem.neighbor_list");
  r = granflow("check " + rods +
               " --set dem.shape=superquadric --set dem.superquadric.blockiness=1.5");
  EXPECT_EQ(r.code, 2);
  expect_contains(r.output, "dem.superquadric.blockiness");
}

// The packing cache is keyed on the values the packing uses, not on how the case spells them: a
// key set to its default, a default written out (the walls' modulus and Poisson ratio equal to
// the grains'), a key the packing does not read (the run's friction and time step, a lid
// pressure without the lid) find the packing made before; another seed packs anew. (A skin
// typed as 0.0012 is not the default 0.25 × 3 × 0.0016 = 0.0012000000000000001: another
// number, another key.)
TEST(Cli, PackingCacheIsKeyedOnResolvedValues) {
  using granflow::test::case_file;
  using granflow::test::fresh_dir;
  using granflow::test::run_command;
  const auto cache = fresh_dir("packing_cache_key");
  auto check = [&](const std::string& sets) {
    return run_command("GRANFLOW_CACHE_DIR=" + cache.string() + " OMP_WAIT_POLICY=passive " +
                       std::string(GRANFLOW_BINARY) + " check " +
                       case_file("column_collapse_dem.toml") +
                       " --set dem.diameter_scale=3 --set dem.time_step=4e-5 " + sets);
  };
  const auto first = check("");
  ASSERT_EQ(first.code, 0) << first.output;
  expect_contains(first.output, "(packed now)");
  for (const char* same :
       {"--set dem.packing.settle_gravity=9.810", "--set dem.skin=0.0",
        "--set dem.wall_youngs_modulus=5.84e6 --set dem.wall_poisson_ratio=0.3",
        "--set dem.friction=0.3 --set dem.time_step=3e-5",
        "--set dem.packing.compress_pressure=3000", "--set 'dem.packing.procedure=\"fast\"'"}) {
    const auto r = check(same);
    EXPECT_EQ(r.code, 0) << same << "\n" << r.output;
    expect_contains(r.output, "(packing read from the cache)");
  }
  const auto other = check("--set case.seed=2");
  EXPECT_EQ(other.code, 0) << other.output;
  expect_contains(other.output, "(packed now)");
}

// The paper's procedure settles under its own g*: a settling gravity set beside it is refused
// (exit 2) before anything is packed, naming the key and what is allowed.
TEST(Cli, PapersPackingProcedureRefusesItsOwnSettlingGravity) {
  using granflow::test::case_file;
  const Result r = granflow("check " + case_file("column_collapse_dem.toml") +
                            " --set 'dem.packing.procedure=\"paper\"'"
                            " --set dem.packing.settle_gravity=0.5");
  EXPECT_EQ(r.code, 2) << r.output;
  expect_contains(r.output, "dem.packing.settle_gravity = 0.5");
  expect_contains(r.output, "allowed: 9.81");
}

}  // namespace

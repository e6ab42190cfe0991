// Nothing lost, no silent NaN: exact restart, blow-up detection with readable last
// outputs, clean interruption by SIGINT, determinism. Each runs the granflow executable on a
// coarse version of the paper's cases.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "../support/run_granflow.hpp"

namespace granflow::test {
namespace {

namespace fs = std::filesystem;

// Coarse cases: a few hundred particles, fractions of a second.
const std::string kDemCoarse = case_file("column_collapse_dem.toml") +
                               " --set dem.diameter_scale=3 --set dem.time_step=4e-5 --set "
                               "case.end_time=0.2 --set output.interval=0.05";
const std::string kSphCoarse =
    case_file("column_collapse_sph.toml") +
    " --set sph.particles_across_width=16 --set case.end_time=0.2 --set output.interval=0.05";

/// Straight run to the end vs the same run stopped half way and restarted: the final
/// checkpoints (every piece of state, with time and step) must be byte-identical.
void expect_exact_restart(const std::string& name, const std::string& case_args, int threads) {
  const fs::path root = fresh_dir(name);
  const std::string t = " --quiet --threads " + std::to_string(threads);
  const auto straight = granflow("run " + case_args + " --out " + (root / "straight").string() + t);
  ASSERT_EQ(straight.code, 0) << straight.output;
  const auto first =
      granflow("run " + case_args + " --out " + (root / "split").string() + t + " --stop-at 0.1");
  ASSERT_EQ(first.code, 1) << first.output;  // stopped, not finished
  EXPECT_NE(first.output.find("Resume with: granflow run --restart"), std::string::npos)
      << first.output;
  const auto second = granflow("run --restart " + (root / "split").string() + t);
  ASSERT_EQ(second.code, 0) << second.output;
  const std::string a = read_file(root / "straight" / "checkpoint.bin");
  const std::string b = read_file(root / "split" / "checkpoint.bin");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "restarted state differs from the straight run";
  // The restarted run's series lists every frame once.
  EXPECT_EQ(read_file(root / "straight" / "particles.pvd"),
            read_file(root / "split" / "particles.pvd"));
}

TEST(Restart, DemIsBitIdentical) {
  expect_exact_restart("restart_dem", kDemCoarse, 1);
}
TEST(Restart, DemIsBitIdenticalWithTwoThreads) {
  // The coarse case has ~700 disks, below dem.parallel_min_particles: force the threads on.
  expect_exact_restart("restart_dem2", kDemCoarse + " --set dem.parallel_min_particles=0", 2);
}
TEST(Restart, SphIsBitIdentical) {
  expect_exact_restart("restart_sph", kSphCoarse, 1);
}

TEST(Restart, DrumTimeAveragesContinueAcrossARestart) {
  // The drum's post-equilibrium statistics accumulate over all frames; they travel in the
  // checkpoint, so the restarted run's summary equals the straight run's.
  const std::string drum = case_file("drum_dem.toml") +
                           " --set dem.diameter_scale=3 --set dem.time_step=4e-5 --set "
                           "case.end_time=0.2 --set output.interval=0.02";
  expect_exact_restart("restart_drum", drum, 1);
  const fs::path root = fs::temp_directory_path() / "granflow_tests" / "restart_drum";
  const auto measures = [&](const char* run) {
    const auto j = nlohmann::json::parse(read_file(root / run / "summary.json"), nullptr, false);
    return j.is_object() && j.contains("measures") ? j["measures"].dump() : std::string();
  };
  ASSERT_FALSE(measures("straight").empty());
  EXPECT_EQ(measures("straight"), measures("split"));
  EXPECT_EQ(read_file(root / "straight" / "drum_surface_mean.csv"),
            read_file(root / "split" / "drum_surface_mean.csv"));
}

TEST(Determinism, SameSeedAndThreadsGiveIdenticalRuns) {
  const fs::path root = fresh_dir("determinism");
  for (const char* run : {"a", "b"}) {
    const auto r =
        granflow("run " + kSphCoarse + " --quiet --threads 2 --out " + (root / run).string());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  EXPECT_TRUE(read_file(root / "a" / "checkpoint.bin") == read_file(root / "b" / "checkpoint.bin"));
}

TEST(Restart, RefusesADamagedCheckpoint) {
  const fs::path root = fresh_dir("damaged");
  const auto r = granflow("run " + kSphCoarse + " --quiet --out " + (root / "run").string() +
                          " --stop-at 0.05");
  ASSERT_EQ(r.code, 1) << r.output;
  const fs::path ckpt = root / "run" / "checkpoint.bin";
  std::string bytes = read_file(ckpt);
  ASSERT_GT(bytes.size(), 100u);
  bytes[bytes.size() / 2] ^= 0x5a;
  std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << bytes;
  const auto restart = granflow("run --restart " + (root / "run").string() + " --quiet");
  EXPECT_EQ(restart.code, 1) << restart.output;
  EXPECT_NE(restart.output.find("damaged"), std::string::npos) << restart.output;
}

TEST(BlowUp, TooLargeATimeStepIsRefusedUnlessAccepted) {
  const auto refused = granflow("check " + kDemCoarse + " --set dem.time_step=2e-3");
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("dem.time_step"), std::string::npos) << refused.output;
}

TEST(BlowUp, StopsWithAMessageAndKeepsTheLastGoodOutputs) {
  const fs::path root = fresh_dir("blowup");
  const fs::path dir = root / "run";
  // A time step far above the contact time, forced past the guard: the contacts explode.
  const auto r = granflow("run " + kDemCoarse +
                          " --set dem.time_step=1e-3 --set dem.accept_time_step=true"
                          " --set case.end_time=1 --set output.interval=0.01 --quiet --out " +
                          dir.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("blew up at step"), std::string::npos) << r.output;
  // The last frame listed in the series is complete and parses.
  const std::string pvd = read_file(dir / "particles.pvd");
  const auto pos = pvd.rfind("frames/particles_");
  ASSERT_NE(pos, std::string::npos) << pvd;
  const std::string last = pvd.substr(pos, pvd.find('"', pos) - pos);
  const auto parsed = run_command("/usr/bin/python3 " + std::string(GRANFLOW_SOURCE_DIR) +
                                  "/tests/io/read_vtp.py " + (dir / last).string());
  EXPECT_EQ(parsed.code, 0) << parsed.output;
  // The last checkpoint is readable: a restart loads it (and stops at once as asked).
  const auto restart = granflow("run --restart " + dir.string() + " --quiet --stop-at 0");
  EXPECT_NE(restart.output.find("stopped as asked"), std::string::npos) << restart.output;
}

TEST(Interrupt, SigintLeavesACheckpointFromWhichTheRunCompletesIdentically) {
  const fs::path root = fresh_dir("sigint");
  // About a second of work, so that the signal (sent at t = 0.1 s of 0.6 s) arrives mid-run.
  const std::string args = case_file("column_collapse_sph.toml") +
                           " --set sph.particles_across_width=30 --set case.end_time=0.6"
                           " --set output.interval=0.05 --quiet --threads 1";
  const auto straight = granflow("run " + args + " --out " + (root / "straight").string());
  ASSERT_EQ(straight.code, 0) << straight.output;

  const fs::path dir = root / "interrupted";
  const std::string cmd = std::string(GRANFLOW_BINARY) + " run " + args + " --out " + dir.string() +
                          " > " + (root / "console.txt").string() + " 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the second frame, then interrupt.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir / "frames" / "particles_000002.vtp") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  const std::string console = read_file(root / "console.txt");
  EXPECT_EQ(WEXITSTATUS(status), 1) << console;
  EXPECT_NE(console.find("interrupted at t ="), std::string::npos) << console;
  EXPECT_NE(console.find("granflow run --restart"), std::string::npos) << console;
  const auto resumed = granflow("run --restart " + dir.string() + " --quiet --threads 1");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_TRUE(read_file(root / "straight" / "checkpoint.bin") == read_file(dir / "checkpoint.bin"));
}

}  // namespace
}  // namespace granflow::test

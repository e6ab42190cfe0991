// granflow command line: run, check, sweep, calibrate, report, config-reference, paper-numbers.
// Exit codes: 0 success, 1 run failed (or interrupted), 2 bad input.
#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "granflow/cases/case_factory.hpp"
#include "granflow/cases/parameter_table.hpp"
#include "granflow/core/error.hpp"
#include "granflow/core/memory_reuse.hpp"
#include "granflow/core/version.hpp"
#include "granflow/parallel/mpi_session.hpp"
#include "granflow/run/calibrate.hpp"
#include "granflow/run/case_check.hpp"
#include "granflow/run/case_loader.hpp"
#include "granflow/run/packing_cache.hpp"
#include "granflow/run/run_driver.hpp"
#include "granflow/run/sweep.hpp"
#include "granflow/study/paper_numbers.hpp"

namespace fs = std::filesystem;
using namespace granflow;

namespace {

fs::path default_out(const std::string& case_path, const std::string& suffix = "") {
  return fs::path("runs") / (fs::path(case_path).stem().string() + suffix);
}

int cmd_check(const std::string& case_path, const std::vector<std::string>& sets) {
  const Config cfg = load_case(case_path, sets);
  std::cout << fmt::format("{}: valid. case {} with {} in {}D\n", case_path,
                           cfg.string("case.type"), cfg.string("case.method"),
                           cfg.integer("case.dimension"));
  const CaseCheck c =
      check_case(cfg, packing_cache_dir(fs::path("runs") / ".packing-cache"), &std::cerr);
  std::cout << fmt::format("  particles          {}\n", c.particles);
  std::cout << fmt::format("  time step          {:.6g} s\n", c.time_step);
  std::cout << fmt::format("  run length         {:.6g} s = {} steps\n", c.end_time,
                           static_cast<long long>(c.steps));
  std::cout << fmt::format("  output every       {:.6g} s\n", c.output_interval);
  for (const auto& q : c.derived)
    std::cout << fmt::format("  {:<18} {:.6g} {}{}\n", q.name, q.value, q.unit,
                             q.note.empty() ? "" : "  (" + q.note + ")");
  return 0;
}

int cmd_run(const std::string& case_path, const std::vector<std::string>& sets,
            const std::string& out, const std::string& restart_dir, int threads, bool quiet,
            double stop_at, const std::string& bricks, bool no_balance, bool pack_whole) {
  RunOptions opt;
  opt.bricks = bricks;
  opt.balance = !no_balance;
  opt.pack_whole = pack_whole;
  opt.threads = threads;
  opt.show_progress = !quiet;
  opt.stop_at = stop_at;
  opt.cache_dir = packing_cache_dir({});
  Config cfg = [&] {
    if (!restart_dir.empty()) {
      if (!case_path.empty() || !sets.empty() || !out.empty())
        throw InputError(
            "--restart DIR continues the run in DIR with its own case.toml; "
            "give no case file, --set or --out with it");
      opt.restart = true;
      opt.out_dir = restart_dir;
      const fs::path ckpt = fs::path(restart_dir) / "checkpoint.bin";
      if (!fs::exists(ckpt))
        throw InputError(
            fmt::format("--restart {}: no checkpoint.bin in that folder", restart_dir));
      return load_case((fs::path(restart_dir) / "case.toml").string(), {});
    }
    if (case_path.empty()) throw InputError("run: give a case file, or --restart RUN_DIR");
    opt.out_dir = out.empty() ? default_out(case_path) : fs::path(out);
    return load_case(case_path, sets);
  }();
  const RunResult r = run_case(cfg, opt, std::cerr);
  if (r.status == RunStatus::Interrupted) return 1;
  std::cerr << fmt::format("granflow: done, t = {:.6g} s, {} steps; results in {}\n", r.time,
                           r.steps, r.out_dir.string());
  return 0;
}

/// Finds scripts/report.py next to the build or in the source tree.
fs::path report_script() {
  const fs::path exe = fs::canonical("/proc/self/exe");
  for (const fs::path& p : {exe.parent_path().parent_path() / "scripts/report.py",
                            fs::path(GRANFLOW_SOURCE_DIR) / "scripts/report.py"})
    if (fs::exists(p)) return p;
  throw RunError("cannot find scripts/report.py (looked beside the executable and in " +
                 std::string(GRANFLOW_SOURCE_DIR) + ")");
}

int cmd_report(const std::string& dir, const std::string& out) {
  if (!fs::is_directory(dir)) throw InputError(fmt::format("report: {} is not a folder", dir));
  // report.py asks this binary for the paper's numbers (granflow paper-numbers).
  std::vector<std::string> args = {"/usr/bin/python3", report_script().string(), dir, "--granflow",
                                   fs::canonical("/proc/self/exe").string()};
  if (!out.empty()) {
    args.push_back("--out");
    args.push_back(out);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  execv(argv[0], argv.data());
  throw RunError("cannot run /usr/bin/python3 (install python3-matplotlib with scripts/deps)");
}

}  // namespace

namespace {

/// The message of a failure, once: on rank 0 for failures every rank meets alike (bad input,
/// a blow-up), on the failing rank with its number otherwise, which then stops all ranks.
int fail(const char* what, const std::exception& e, int code, bool on_all_ranks) {
  const int rank = parallel::mpi_rank();
  if (rank == 0 || !on_all_ranks) {
    if (parallel::mpi_size() > 1 && !on_all_ranks)  // C stdio: the rank's own, never muted
      std::fprintf(stderr, "granflow: rank %d: %s%s\n", rank, what, e.what());
    else
      std::cerr << "granflow: " << what << e.what() << "\n";
  }
  if (parallel::mpi_size() > 1 && !on_all_ranks) parallel::mpi_abort(code);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  parallel::MpiSession mpi(argc, argv);  // MPI only under mpirun
  reuse_freed_memory();
  CLI::App app{"granflow: granular flows with DEM and SPH, side by side"};
  app.require_subcommand(1);
  // The build's features, so that scripts (and the MPI tests) can tell what this binary runs.
  app.set_version_flag("--version", fmt::format("granflow {} ({}), MPI {}", kVersion, kGitCommit,
                                                parallel::built_with_mpi() ? "on" : "off"));

  std::string case_path, out, restart_dir, dir, bricks;
  std::vector<std::string> sets, vary, fits, targets;
  std::string target_profile;
  int threads = 0, jobs = 0, max_evals = 12, ranks_per_run = 1;
  bool quiet = false, no_balance = false, pack_whole = false;
  double stop_at = -1.0, xtol = 0.0;

  auto* run = app.add_subcommand("run", "Run a case; writes a run folder");
  run->add_option("case", case_path, "Case file (TOML)");
  run->add_option("--set", sets, "Override a key: --set key=value (repeatable)");
  run->add_option("--out", out, "Run folder (default runs/<case name>)");
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--restart", restart_dir, "Continue the run in RUN_DIR from its checkpoint");
  run->add_option("--stop-at", stop_at,
                  "Stop at this simulated time with a checkpoint, as if interrupted");
  run->add_flag("--quiet", quiet, "No progress line");
  run->add_option("--bricks", bricks,
                  "MPI (mpirun -np N): the grid of bricks, AxB or AxBxC with product N "
                  "(default: the least face area for the particles' extent; docs/parallel.md)");
  run->add_flag("--no-balance", no_balance,
                "MPI: brick cuts even over the case's domain box, never moved (default: they "
                "follow the particles)");
  run->add_flag("--pack-whole", pack_whole,
                "MPI: a new DEM packing is made whole on rank 0, the plain run's packing for the "
                "same threads (default: by bricks over the ranks; docs/parallel.md)");

  auto* check = app.add_subcommand("check", "Validate a case and print its derived quantities");
  check->add_option("case", case_path, "Case file (TOML)")->required();
  check->add_option("--set", sets, "Override a key: --set key=value (repeatable)");

  auto* sweep = app.add_subcommand("sweep", "Run a case for each value of one or two keys");
  sweep->add_option("case", case_path, "Case file (TOML)")->required();
  sweep->add_option("--vary", vary, "key=v1,v2,... (one or two)")->required();
  sweep->add_option("--set", sets, "Override a key for every run");
  sweep->add_option("--out", out, "Sweep folder (default runs/<case>-sweep)");
  sweep->add_option("--threads", threads, "Thread budget shared by the runs (default: all cores)");
  sweep->add_option("--jobs", jobs, "Runs at once (default: the thread budget)");
  sweep
      ->add_option("--ranks-per-run", ranks_per_run,
                   "Run each case through mpirun on this many MPI ranks (docs/parallel.md)")
      ->check(CLI::Range(1, 100000));

  auto* calibrate = app.add_subcommand("calibrate", "Fit one key to a target with Brent's method");
  calibrate->add_option("case", case_path, "Case file (TOML)")->required();
  calibrate->add_option("--fit", fits, "key=lo..hi")->required()->expected(1);
  calibrate->add_option("--target", targets, "measure=value, e.g. runout_m=0.42 (repeatable)");
  calibrate->add_option("--target-profile", target_profile,
                        "Reference free surface CSV (x,y): minimise the discrepancy");
  calibrate->add_option("--set", sets, "Override a key for every run");
  calibrate->add_option("--out", out, "Calibration folder (default runs/<case>-calibrate)");
  calibrate->add_option("--threads", threads, "Threads per run");
  calibrate->add_option("--max-evals", max_evals, "Most runs to make")->check(CLI::Range(3, 200));
  calibrate->add_option("--xtol", xtol, "Tolerance on the key (default 1% of the interval)");
  calibrate
      ->add_option("--ranks-per-run", ranks_per_run,
                   "Run each case through mpirun on this many MPI ranks (docs/parallel.md)")
      ->check(CLI::Range(1, 100000));

  auto* report = app.add_subcommand(
      "report", "Make the report (HTML + PNG) of a run, sweep or comparison folder");
  report->add_option("dir", dir, "Run, sweep or comparison folder")->required();
  report->add_option("--out", out, "Report folder (default DIR/report)");

  auto* reference =
      app.add_subcommand("config-reference", "Print the case-file reference (Markdown)");
  auto* paper = app.add_subcommand(
      "paper-numbers", "Print the paper's published numbers as JSON (read by the report)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*run)
      return cmd_run(case_path, sets, out, restart_dir, threads, quiet, stop_at, bricks, no_balance,
                     pack_whole);
    if (*check) return cmd_check(case_path, sets);
    if ((*sweep || *calibrate) && parallel::mpi_active())
      throw InputError(std::string(*sweep ? "sweep" : "calibrate") +
                       " runs its cases as child processes: start it without mpirun (with "
                       "--ranks-per-run N each case runs on N ranks)");
    if (*sweep) {
      SweepOptions o{case_path,
                     sets,
                     vary,
                     out.empty() ? default_out(case_path, "-sweep") : fs::path(out),
                     threads > 0 ? threads : omp_get_max_threads(),
                     jobs,
                     ranks_per_run};
      return run_sweep(o, std::cerr);
    }
    if (*calibrate) {
      CalibrationOptions o{
          case_path,      sets,
          fits.front(),   targets,
          target_profile, out.empty() ? default_out(case_path, "-calibrate") : fs::path(out),
          threads,        max_evals,
          xtol,           ranks_per_run};
      return run_calibration(o, std::cerr);
    }
    if (*report) return cmd_report(dir, out);
    if (*reference) {
      std::cout << config_reference_markdown(all_parameters());
      return 0;
    }
    if (*paper) {
      std::cout << paper_numbers_json();
      return 0;
    }
  } catch (const InputError& e) {
    return fail("error: ", e, 2, true);
  } catch (const CollectiveRunError& e) {
    return fail("run failed: ", e, 1, true);
  } catch (const RunError& e) {
    return fail("run failed: ", e, 1, parallel::mpi_size() == 1);
  } catch (const std::exception& e) {
    return fail("internal error: ", e, 1, parallel::mpi_size() == 1);
  }
  return 0;
}

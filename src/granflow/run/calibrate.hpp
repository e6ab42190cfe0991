#pragma once
// `granflow calibrate`: the value of one key in [lo, hi] that best matches a target — a
// reference free surface (minimising the discrepancy) or measures such as run-out and height —
// by Brent's bounded method, one child run per evaluation, every evaluation logged.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace granflow {

struct CalibrationOptions {
  std::string case_path;
  std::vector<std::string> sets;
  std::string fit;                   // "key=lo..hi"
  std::vector<std::string> targets;  // "measure=value", e.g. "runout_m=0.42"
  std::string target_profile;        // CSV (x,y): minimise discrepancy_cm2 against it
  std::filesystem::path out_dir;
  int threads = 0;
  int max_evaluations = 12;
  double x_tolerance = 0.0;  // 0: 1 % of the interval
  int ranks_per_run = 1;     // > 1: each run through `mpirun -np ranks_per_run`
};

/// Returns the exit code: 0 on success, 1 if a run failed, 2 for bad input.
int run_calibration(const CalibrationOptions& options, std::ostream& console);

}  // namespace granflow

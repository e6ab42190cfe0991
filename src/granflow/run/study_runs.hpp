#pragma once
// What sweeps and calibration share: child `granflow run`s of one case with overrides, and the
// measures read back from each run's summary.json.

#include <filesystem>
#include <string>
#include <vector>

#include "granflow/core/simulation.hpp"

namespace granflow {

struct StudyRun {
  std::string name;               // folder name, e.g. "dem.rolling_friction=0.05"
  std::vector<std::string> sets;  // overrides of this run (after the common ones)
  std::filesystem::path dir;      // the run folder
  int exit_code = -1;
  std::vector<Quantity> measures;  // from summary.json (empty if the run failed)
};

/// Validates every run's overrides up front (an InputError names the bad one), then runs them
/// as child processes, `jobs` at a time with `threads` each (on `ranks` MPI ranks each, through
/// mpirun, when above 1), and reads their summaries.
void execute_study_runs(const std::string& case_path, const std::vector<std::string>& common_sets,
                        std::vector<StudyRun>& runs, int jobs, int threads, int ranks = 1);

}  // namespace granflow

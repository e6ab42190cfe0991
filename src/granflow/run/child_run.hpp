#pragma once
// Runs `granflow run` in child processes (for sweeps and calibration): a crash or blow-up of
// one run cannot take the study down, and each run writes its own folder.
#include <filesystem>
#include <string>
#include <vector>

namespace granflow {

struct ChildRun {
  std::vector<std::string> args;  // arguments after "granflow"
  std::filesystem::path log;      // stdout+stderr of the child go here
  int ranks = 1;                  // > 1: started as `mpirun -np ranks granflow …`
  int exit_code = -1;             // filled in by run_children
};

/// Runs the jobs, at most `parallel` at a time, and fills in each exit code.
void run_children(std::vector<ChildRun>& runs, int parallel);

}  // namespace granflow

#pragma once
// The time loop around a Simulation: output frames and measures at output times, progress,
// checkpoints, blow-up detection, clean interruption, and the run folder (see README).
#include <filesystem>
#include <iosfwd>
#include <string>

#include "granflow/config/config.hpp"

namespace granflow {

struct RunOptions {
  std::filesystem::path out_dir;    // the run folder
  std::filesystem::path cache_dir;  // packing cache; empty: <out_dir>/../.packing-cache
  int threads = 0;                  // 0: OpenMP default
  bool restart = false;             // continue from out_dir/checkpoint.bin
  bool show_progress = true;
  double stop_at = -1.0;    // >= 0: stop (as if interrupted, with a checkpoint) at this time
  std::string bricks;       // MPI: the brick grid, e.g. "2x1" (empty: chosen from the extent)
  bool balance = true;      // MPI: the cuts follow the particles (off: even over the domain box)
  bool pack_whole = false;  // MPI: a new DEM packing is made whole on rank 0 (else by bricks)
};

enum class RunStatus { Completed, Interrupted };

struct RunResult {
  RunStatus status = RunStatus::Completed;
  std::filesystem::path out_dir;
  double time = 0.0;
  std::int64_t steps = 0;
};

/// Runs cfg's case to case.end_time (a RunSession stepped to the end). Throws InputError for
/// bad input and RunError for a failed run (blow-up, I/O); in both the files written so far
/// stay valid.
RunResult run_case(const Config& cfg, const RunOptions& options, std::ostream& console);

}  // namespace granflow

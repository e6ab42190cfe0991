#pragma once
// Versioned binary checkpoints of a whole Simulation, written atomically.
#include <cstdint>
#include <filesystem>
#include <string>

#include "granflow/core/simulation.hpp"

namespace granflow {

struct CheckpointInfo {
  std::string method;       // must match on restart
  std::string case_digest;  // digest of the resolved case text: must match on restart
  double time = 0.0;
  std::int64_t step = 0;
};

/// What a checkpoint's header says, read without loading any state.
struct CheckpointHeader {
  CheckpointInfo info;
  std::string granflow_version;  // the version that wrote the file
};

/// The format version this build writes and reads; bump it whenever the layout of the file or
/// of any method's save_state changes.
inline constexpr std::uint32_t kCheckpointFormat = 1;

/// Writes magic, format version, info, then the simulation's own state; atomic.
void write_checkpoint(const std::filesystem::path& path, const Simulation& sim,
                      const CheckpointInfo& info);
/// Reads the header (refusing another format version or a damaged file with a clear RunError)
/// and, if it matches `expected`, the simulation state into `sim`.
CheckpointInfo read_checkpoint(const std::filesystem::path& path, Simulation& sim,
                               const CheckpointInfo& expected);
/// The header of a checkpoint (after the same magic, format and checksum checks), without
/// loading any state: what a restart reports before it builds the simulation.
CheckpointHeader read_checkpoint_header(const std::filesystem::path& path);

}  // namespace granflow

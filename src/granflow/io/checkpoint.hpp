#pragma once
// Versioned binary checkpoints of a whole Simulation, written atomically.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "granflow/core/binary_io.hpp"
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
inline constexpr std::uint32_t kCheckpointFormat = 4;  // 2: the "extra" section; 3: DEM inv_ip;
                                                       // 4: 8-wide shape warm starts

/// State kept beside the simulation's (the run's accumulated measures): written by `save`,
/// read back by `load`, which must consume exactly what `save` wrote.
using SaveExtra = std::function<void(BinaryWriter&)>;
using LoadExtra = std::function<void(BinaryReader&)>;

/// Writes magic, format version, info, the simulation's own state, then the extra state (an
/// empty section without `save_extra`); atomic.
void write_checkpoint(const std::filesystem::path& path, const Simulation& sim,
                      const CheckpointInfo& info, const SaveExtra& save_extra = {});
/// Reads the header (refusing another format version or a damaged file with a clear RunError)
/// and, if it matches `expected`, the simulation state into `sim` and the extra state through
/// `load_extra` (skipped without it).
CheckpointInfo read_checkpoint(const std::filesystem::path& path, Simulation& sim,
                               const CheckpointInfo& expected, const LoadExtra& load_extra = {});
/// The header of a checkpoint (after the same magic, format and checksum checks), without
/// loading any state: what a restart reports before it builds the simulation.
CheckpointHeader read_checkpoint_header(const std::filesystem::path& path);

}  // namespace granflow

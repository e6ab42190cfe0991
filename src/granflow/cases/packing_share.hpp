#pragma once
// How the ranks of a distributed run set up a DEM case from the packing cache (docs/parallel.md
// Set-up by bricks).
#include <functional>

#include "granflow/core/shared_file_reading.hpp"

namespace granflow {

struct PackingShare {
  /// The rank that checks the cache and packs where it must (rank 0); the others hold no
  /// particle until they read their bricks' from the cache.
  bool packer = true;
  /// Returns on every rank once the packer has checked or written the cache.
  std::function<void()> wait_for_packer = [] {};
  /// How the ranks then read the cache file, in lockstep (rank 0 reads the disk); null: each
  /// reads it itself.
  const SharedFileReading* reading = nullptr;
};

}  // namespace granflow

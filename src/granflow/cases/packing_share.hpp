#pragma once
// How the ranks of a distributed run set up a DEM case from the packing cache (docs/parallel.md
// Set-up by bricks).
#include <functional>
#include <memory>

#include "granflow/core/shared_file_reading.hpp"
#include "granflow/dem/packing.hpp"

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
  /// Where the cache holds no packing for the case: every rank's part in packing it by bricks
  /// (parallel/packing_bricks.hpp); empty: the packer packs the whole bed alone.
  std::function<std::unique_ptr<dem::PackingRanks<2>>()> bricks_2d;
  std::function<std::unique_ptr<dem::PackingRanks<3>>()> bricks_3d;
  /// The packer's `value`, on every rank (collective).
  std::function<bool(bool)> from_packer = [](bool value) { return value; };

  template <int D>
  std::unique_ptr<dem::PackingRanks<D>> bricks() const {
    if constexpr (D == 2)
      return bricks_2d ? bricks_2d() : nullptr;
    else
      return bricks_3d ? bricks_3d() : nullptr;
  }
};

}  // namespace granflow

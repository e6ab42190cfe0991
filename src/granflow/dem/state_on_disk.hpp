#pragma once
// A whole DEM system's state in a file (a checkpoint or the packing cache) that a rank of a
// distributed run reads only its share of (docs/parallel.md Set-up by bricks), and how it
// chooses that share.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <ios>
#include <vector>

#include "granflow/core/binary_io.hpp"
#include "granflow/core/vec.hpp"

namespace granflow::dem {

/// f(x) for every position of a whole system, in the file's order, read from the file (it may
/// be called several times).
template <int D>
using PositionSweep = std::function<void(const std::function<void(const Vec<D>&)>&)>;

/// Which particles of a whole system's state a rank keeps (DemSystem::load_state_share): `cut`,
/// if set, first visits every position through the sweep it is given, as often as it needs
/// (the cuts of a restart); then `keeps` says of each position whether the particle is kept.
template <int D>
struct ShareChoice {
  std::function<void(const PositionSweep<D>&)> cut;
  std::function<bool(const Vec<D>&)> keeps;
};

template <int D>
struct StateOnDisk {
  std::uint64_t count = 0;        // particles
  std::streampos x_data, r_data;  // where the values of their positions and radii start
  /// Opens the file and calls its argument with a reader at the start of the state
  /// (save_state's format), for DemSystem::load_state_share.
  std::function<void(const std::function<void(BinaryReader&)>&)> read;
  /// f(x_i, r_i) for every particle, in the file's order, read a chunk of each array at a
  /// time: the bricks' cuts and the ghosts' reach are made from them before any particle is
  /// read whole, and no rank holds every position.
  void sweep(const std::function<void(const Vec<D>&, double)>& f) const {
    constexpr std::uint64_t kChunk = 1 << 14;
    std::vector<Vec<D>> x(static_cast<std::size_t>(std::min(count, kChunk)));
    std::vector<double> r(x.size());
    read([&](BinaryReader& in) {
      for (std::uint64_t at = 0; at < count; at += kChunk) {
        const auto m = static_cast<std::size_t>(std::min(kChunk, count - at));
        in.seek(x_data + static_cast<std::streamoff>(at * sizeof(Vec<D>)));
        in.get_elements(x.data(), m);
        in.seek(r_data + static_cast<std::streamoff>(at * sizeof(double)));
        in.get_elements(r.data(), m);
        for (std::size_t k = 0; k < m; ++k) f(x[k], r[k]);
      }
    });
  }
};

}  // namespace granflow::dem

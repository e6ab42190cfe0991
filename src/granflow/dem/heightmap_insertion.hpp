#pragma once
// Insertion of a packing's grains without overlap, dense from the start: each grain, in the
// mixture's random order, is dropped onto the surface of those placed before it (a height map
// of their upper envelope) at the lowest of a few random positions, so that the bed starts at
// about two thirds of its settled solid fraction and the settling has little height to fall.
#include <vector>

#include "granflow/core/vec.hpp"
#include "granflow/dem/packing.hpp"

namespace granflow::dem {

/// Where the grains of `radii` go in the box [x_lo, x_hi] (× [z_lo, z_hi] in 3D) above
/// y_floor: every pair at least `gap` apart, and `gap` from the side walls and the floor.
/// Deterministic for a given `rng` state.
template <int D>
std::vector<Vec<D>> heightmap_positions(const std::vector<double>& radii,
                                        const PackingRegion& region, double gap, SplitMix64& rng);

}  // namespace granflow::dem

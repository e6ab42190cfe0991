#pragma once
// A simulation spread over the ranks of an MPI run (docs/parallel.md).
#include <memory>
#include <string>
#include <vector>

#include "granflow/cases/packing_share.hpp"
#include "granflow/core/simulation.hpp"

namespace granflow::parallel {

/// `sim` (set up whole on every rank) spread over the ranks of MPI_COMM_WORLD: its particles,
/// frames, diagnostics, health and checkpoints then span all ranks. `sim` itself where there
/// is one rank. DEM by domain decomposition (distributed_dem.hpp); SPH by chunks of rows over
/// a state that every rank holds (distributed_sph.hpp; InputError with `bricks`).
/// `bricks`: the grid of bricks, "AxB" (2D) or "AxBxC" (3D), whose product is the rank count;
/// empty: the grid of least face area for the particles' extent. `balance`: the cuts follow
/// the particles (set-up, and when a rank holds 10 % more than the mean); off: even over the
/// case's domain box, never moved.
std::unique_ptr<Simulation> distribute_simulation(std::unique_ptr<Simulation> sim,
                                                  const std::string& bricks = {},
                                                  bool balance = true);

/// Has the ranks of MPI_COMM_WORLD pack a new DEM bed by bricks (packing_bricks.hpp) in the
/// set-up that `share` steers; nothing without MPI.
void share_packing_by_bricks(PackingShare& share);

}  // namespace granflow::parallel

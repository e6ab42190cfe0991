#pragma once
// A simulation spread over the ranks of an MPI run (docs/parallel.md).
#include <memory>

#include "granflow/core/simulation.hpp"

namespace granflow::parallel {

/// `sim` (set up whole on every rank) split over the ranks of MPI_COMM_WORLD by domain
/// decomposition: its particles, frames, diagnostics, health and checkpoints then span all
/// ranks. `sim` itself where there is one rank. DEM only: InputError for SPH on several ranks.
std::unique_ptr<Simulation> distribute_simulation(std::unique_ptr<Simulation> sim);

}  // namespace granflow::parallel

#pragma once
// A distributed DEM system written as one whole system (docs/parallel.md Output): the plain
// format of DemSystem::save_state, sorted by id, on rank 0 one window of ids at a time
// (id_order.hpp), so that no rank holds the whole system. Its list is a half list by index,
// marked not valid (rebuilt at the first step). A checkpoint and a packing made by bricks are
// written so; any number of ranks, or a plain run, reads them.
#include <mpi.h>

#include "granflow/core/binary_io.hpp"
#include "granflow/dem/dem_system.hpp"

namespace granflow::parallel {

/// Every rank of `comm` calls it with its share `s` (owned particles first, then ghosts);
/// rank 0 writes to `out` (the others' `out` is not used).
template <int D>
void write_whole_state(BinaryWriter& out, const dem::DemSystem<D>& s, MPI_Comm comm);

extern template void write_whole_state<2>(BinaryWriter&, const dem::DemSystem<2>&, MPI_Comm);
extern template void write_whole_state<3>(BinaryWriter&, const dem::DemSystem<3>&, MPI_Comm);

}  // namespace granflow::parallel

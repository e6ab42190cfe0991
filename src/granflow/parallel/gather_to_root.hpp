#pragma once
// Gathers of plain values on rank 0 (MPI builds only).
#include <fmt/format.h>
#include <mpi.h>

#include <cstddef>
#include <limits>
#include <type_traits>
#include <vector>

#include "granflow/core/error.hpp"

namespace granflow::parallel {

/// Every rank's n values from `local`, concatenated in rank order, on rank 0 (empty elsewhere),
/// received straight into the result (bytes: MPI_Gatherv counts in bytes, each rank's below
/// 2 GiB).
template <class T>
std::vector<T> gather_to_root(MPI_Comm comm, const T* local, std::size_t n) {
  static_assert(std::is_trivially_copyable_v<T>);
  int size = 1, rank = 0;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  const std::size_t bytes = n * sizeof(T);
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw RunError(fmt::format("a rank's share of a gather is {} bytes, above MPI's 2 GiB", bytes));
  int mine = static_cast<int>(bytes);
  std::vector<int> counts(size), disp(size);
  MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  std::size_t total = 0;
  for (int r = 0; r < size && rank == 0; ++r) {
    if (total > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw RunError(fmt::format("a gather of {}+ bytes on rank 0, above MPI's 2 GiB", total));
    disp[r] = static_cast<int>(total);
    total += static_cast<std::size_t>(counts[r]);
  }
  std::vector<T> all(rank == 0 ? total / sizeof(T) : 0);
  MPI_Gatherv(local, mine, MPI_BYTE, all.data(), counts.data(), disp.data(), MPI_BYTE, 0, comm);
  return all;
}
template <class T>
std::vector<T> gather_to_root(MPI_Comm comm, const std::vector<T>& local) {
  return gather_to_root(comm, local.data(), local.size());
}

}  // namespace granflow::parallel

#if GRANFLOW_HAS_MPI
#include "granflow/parallel/id_order.hpp"

#include <numeric>

namespace granflow::parallel {

IdOrder::IdOrder(MPI_Comm comm, const std::uint32_t* ids, std::size_t n)
    : comm_(comm), ids_(ids), order_(n) {
  MPI_Comm_rank(comm, &rank_);
  std::iota(order_.begin(), order_.end(), 0u);
  std::sort(order_.begin(), order_.end(),
            [&](std::uint32_t a, std::uint32_t b) { return ids[a] < ids[b]; });
  std::uint64_t count = n, largest = n > 0 ? ids[order_.back()] : 0;
  MPI_Allreduce(MPI_IN_PLACE, &count, 1, MPI_UINT64_T, MPI_SUM, comm);
  MPI_Allreduce(MPI_IN_PLACE, &largest, 1, MPI_UINT64_T, MPI_MAX, comm);
  total_ = count;
  if (total_ == 0) return;
  bits_.assign(largest / 64 + 1, 0);
  for (std::size_t i = 0; i < n; ++i) bits_[ids[i] / 64] |= std::uint64_t{1} << (ids[i] % 64);
  MPI_Allreduce(MPI_IN_PLACE, bits_.data(), static_cast<int>(bits_.size()), MPI_UINT64_T, MPI_BOR,
                comm);
  before_.resize(bits_.size());
  // The windows start at the ids of places 0, kWindow, 2 kWindow, …; the last ends past the
  // largest id.
  std::uint64_t seen = 0;
  for (std::size_t k = 0; k < bits_.size(); ++k) {
    before_[k] = seen;
    for (std::uint64_t word = bits_[k]; word != 0; word &= word - 1, ++seen)
      if (seen % kWindow == 0) cuts_.push_back(64 * k + __builtin_ctzll(word));
  }
  cuts_.push_back(largest + 1);
}

}  // namespace granflow::parallel
#endif

#pragma once
// The order of the particles' ids over the ranks, for writing the ranks' particles on rank 0 in
// that order a window of ids at a time (the distributed DEM checkpoint and frames,
// docs/parallel.md Output): no rank holds the whole system's ids, their order or a gathered
// array of the whole system. Every rank holds which ids exist, one bit per id up to the largest and
// a count per 64 of them, so that each can say where in the order any particle lies (a pair's
// partner).
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "granflow/core/binary_io.hpp"
#include "granflow/parallel/gather_to_root.hpp"

namespace granflow::parallel {

class IdOrder {
 public:
  /// Ids in a window: the rows rank 0 holds at once (times their elements).
  static constexpr std::uint64_t kWindow = 4096;

  /// `ids`: this rank's n particles' ids, distinct over the ranks (kept by pointer: valid while
  /// this lives). Collective over `comm`.
  IdOrder(MPI_Comm comm, const std::uint32_t* ids, std::size_t n);

  /// The number of particles on all ranks.
  std::uint64_t total() const { return total_; }
  /// Whether some rank holds a particle with this id.
  bool exists(std::uint32_t id) const {
    const std::uint64_t w = id / 64;
    return w < bits_.size() && (bits_[w] >> (id % 64) & 1u) != 0;
  }
  /// The place of an existing id in the order of all ids.
  std::uint64_t place(std::uint32_t id) const {
    const std::uint64_t w = id / 64, below = (std::uint64_t{1} << (id % 64)) - 1;
    return before_[w] + static_cast<std::uint64_t>(__builtin_popcountll(bits_[w] & below));
  }
  /// Σ count(i) over every rank's particles, on rank 0 (0 elsewhere). Collective.
  template <class Count>
  std::uint64_t sum_on_root(Count&& count) const {
    std::uint64_t mine = 0, all = 0;
    for (std::uint32_t i : order_) mine += count(i);
    MPI_Reduce(&mine, &all, 1, MPI_UINT64_T, MPI_SUM, 0, comm_);
    return all;
  }
  /// Writes on rank 0 (`out`; null on the others) the elements of every rank's particles, the
  /// particles in the order of their ids: `add(i, v)` appends particle i's (any number) to v;
  /// `finish(v)`, on rank 0, may change each window's ordered elements before they are written.
  /// Writes no count (BinaryWriter::put_elements). Collective.
  template <class T, class Add, class Finish>
  void write(BinaryWriter* out, Add&& add, Finish&& finish) const {
    send<T>(add, [&](std::vector<T>& v) {
      finish(v);
      if (out) out->put_elements(v.data(), v.size());
    });
  }
  template <class T, class Add>
  void write(BinaryWriter* out, Add&& add) const {
    write<T>(out, add, [](std::vector<T>&) {});
  }
  /// As write, each window's ordered elements given to `take(v)` on rank 0 (not called on the
  /// others). Collective.
  template <class T, class Add, class Take>
  void send(Add&& add, Take&& take) const;

 private:
  MPI_Comm comm_;
  int rank_ = 0;  // in comm_: rank 0 takes the ordered windows
  const std::uint32_t* ids_;
  std::vector<std::uint32_t> order_;   // this rank's particles sorted by id
  std::vector<std::uint64_t> bits_;    // bit id % 64 of word id / 64: the id exists
  std::vector<std::uint64_t> before_;  // existing ids below word k
  std::vector<std::uint64_t> cuts_;    // window k: the ids in [cuts_[k], cuts_[k + 1])
  std::uint64_t total_ = 0;
};

template <class T, class Add, class Take>
void IdOrder::send(Add&& add, Take&& take) const {
  std::vector<std::uint32_t> rows;  // (id, element count) of this rank's particles in the window
  std::vector<T> elements, ordered;
  std::vector<std::uint64_t> start(kWindow), length(kWindow);
  std::size_t next = 0;
  for (std::size_t w = 0; w + 1 < cuts_.size(); ++w) {
    rows.clear();
    elements.clear();
    for (; next < order_.size() && ids_[order_[next]] < cuts_[w + 1]; ++next) {
      const std::size_t before = elements.size();
      add(order_[next], elements);
      rows.push_back(ids_[order_[next]]);
      rows.push_back(static_cast<std::uint32_t>(elements.size() - before));
    }
    const std::vector<std::uint32_t> all_rows = gather_to_root(comm_, rows);
    const std::vector<T> all = gather_to_root(comm_, elements);
    if (rank_ != 0) continue;
    // The window holds the ids of places [w kWindow, w kWindow + m): each one's elements, found
    // in `all` (rank by rank, each rank's in its rows' order), copied in the order of places.
    const std::uint64_t base = w * kWindow;
    const std::size_t m = static_cast<std::size_t>(std::min(kWindow, total_ - base));
    std::fill_n(length.begin(), m, 0);
    std::uint64_t at = 0;
    for (std::size_t k = 0; k < all_rows.size(); k += 2) {
      const std::size_t slot = static_cast<std::size_t>(place(all_rows[k]) - base);
      start[slot] = at;
      length[slot] = all_rows[k + 1];
      at += all_rows[k + 1];
    }
    ordered.clear();
    for (std::size_t s = 0; s < m; ++s)
      ordered.insert(ordered.end(), all.begin() + static_cast<std::ptrdiff_t>(start[s]),
                     all.begin() + static_cast<std::ptrdiff_t>(start[s] + length[s]));
    take(ordered);
  }
}

}  // namespace granflow::parallel

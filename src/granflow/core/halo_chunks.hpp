#pragma once
// A half-list loop over rows on several threads, by chunks with halos: chunk c owns rows
// [row(c), row(c + 1)) and writes their sums itself; what it adds to later rows (the reactions
// on partners j > i) goes to its own halo, which reaches up to halo_end(c). Once every chunk
// that reaches chunk c is done, c's rows add those halos in chunk order. So each row's sum is
// the same on any number of threads above one, whichever thread ran which chunk (ChunkQueue).
// A thread finishes (halos, then whatever the caller does per row) the chunks it computed,
// where their data is in its cache, each as soon as its sources are done, instead of waiting
// at a barrier for all of them.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include "granflow/core/chunk_layout.hpp"
#include "granflow/core/chunk_queue.hpp"

namespace granflow {

class HaloChunks {
 public:
  /// Chunks of about `chunk_rows` of the `rows` rows of a CSR list (row i's partners
  /// partner[offsets[i]] … partner[offsets[i + 1] − 1], each > i), tapered (chunk_layout.hpp);
  /// a function of the list alone, so the same after a restart.
  void layout(std::int64_t rows, std::int64_t chunk_rows, const std::uint32_t* offsets,
              const std::uint32_t* partner, int threads) {
    tapered_chunk_rows(rows, chunk_rows, row_);
    const auto nc = static_cast<std::int64_t>(row_.size()) - 1;
    halo_end_.resize(nc);
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::int64_t c = 0; c < nc; ++c) {
      std::int64_t end = row_[c + 1];
      for (std::uint32_t k = offsets[row_[c]]; k < offsets[row_[c + 1]]; ++k)
        end = std::max<std::int64_t>(end, std::int64_t{partner[k]} + 1);
      halo_end_[c] = end;
    }
    halo_at_.resize(nc + 1);
    halo_at_[0] = 0;
    for (std::int64_t c = 0; c < nc; ++c)
      halo_at_[c + 1] = halo_at_[c] + (halo_end_[c] - row_[c + 1]);
    // The first chunk whose halo reaches chunk c: a binary search in the running maximum of
    // the halo ends (chunks in between that do not reach it add nothing).
    reach_.resize(nc);
    for (std::int64_t c = 0; c < nc; ++c)
      reach_[c] = std::max(halo_end_[c], c > 0 ? reach_[c - 1] : std::int64_t{0});
    first_source_.resize(nc);
    for (std::int64_t c = 0; c < nc; ++c)
      first_source_[c] = static_cast<int>(
          std::upper_bound(reach_.begin(), reach_.begin() + c, row_[c]) - reach_.begin());
    valid_ = true;
  }
  /// The layout no longer matches the list (a new list was built).
  void invalidate() {
    valid_ = false;
  }
  bool valid() const {
    return valid_;
  }
  int count() const {
    return static_cast<int>(row_.size()) - 1;
  }
  std::int64_t row(int c) const {
    return row_[c];
  }
  /// Halo entries of all chunks together; chunk c's are [halo_at(c), halo_at(c + 1)), entry
  /// h standing for row row(c + 1) + h − halo_at(c).
  std::int64_t halo_size() const {
    return halo_at_.back();
  }
  std::int64_t halo_at(int c) const {
    return halo_at_[c];
  }

  /// On `threads` threads (one parallel region): compute(c) for every chunk, then, per chunk
  /// once the chunks that reach it are done, add(i, h) for each halo entry h reaching its row
  /// i, in chunk order, and finish(c).
  template <class Compute, class Add, class Finish>
  void run(int threads, Compute&& compute, Add&& add, Finish&& finish) {
    const int nc = count();
    queue_.reset(nc, threads);
    done_.resize(nc);
    taken_.resize(threads);
    const std::uint64_t epoch = ++epoch_;
    // Chunk c's rows are read (as partners) and written (as reactions) by chunks
    // first_source_[c] … c only.
    auto sources_done = [&](int c) {
      for (int u = first_source_[c]; u <= c; ++u)
        if (std::atomic_ref<std::uint64_t>(done_[u]).load(std::memory_order_acquire) != epoch)
          return false;
      return true;
    };
#pragma omp parallel num_threads(threads)
    {
      const int tid = omp_get_thread_num();
      std::vector<int>& mine = taken_[tid];
      mine.clear();
      for (int c = queue_.next(tid); c >= 0; c = queue_.next(tid)) {
        mine.push_back(c);
        compute(c);
        std::atomic_ref<std::uint64_t>(done_[c]).store(epoch, std::memory_order_release);
      }
      std::sort(mine.begin(), mine.end());
      for (std::size_t left = mine.size(), before = left + 1; left > 0;) {
#if defined(__x86_64__)
        if (left == before) __builtin_ia32_pause();  // waiting for another thread's chunk
#endif
        before = left;
        for (int& c : mine) {
          if (c < 0 || !sources_done(c)) continue;
          const std::int64_t lo = row_[c], hi = row_[c + 1];
          for (int u = first_source_[c]; u < c; ++u) {
            const std::int64_t base = row_[u + 1] - halo_at_[u];  // row of halo entry 0
            for (std::int64_t i = lo; i < std::min(hi, halo_end_[u]); ++i) add(i, i - base);
          }
          finish(c);
          c = -1;  // finished
          --left;
        }
      }
    }
  }

 private:
  std::vector<std::int64_t> row_, halo_end_, reach_, halo_at_;
  std::vector<int> first_source_;
  // done_[c] == epoch_: chunk c's sums of this run are written (read with acquire by the
  // threads that finish the chunks it reaches). taken_[t]: thread t's chunks.
  std::vector<std::uint64_t> done_;
  std::uint64_t epoch_ = 0;
  std::vector<std::vector<int>> taken_;
  ChunkQueue queue_;
  bool valid_ = false;
};

}  // namespace granflow

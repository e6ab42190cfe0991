#pragma once
// Chunks 0 … C−1 of a loop shared out to the threads of one parallel region. Thread t starts on
// its own contiguous share (about the rows it touched in the loops before, so its data is in
// its cache) and takes it from the front; a thread whose share is done takes the last chunks of
// the others' shares from the back. So a thread on a slower or busier core does less, and the
// split adapts step by step. Which thread runs a chunk varies from run to run: what a chunk
// computes must not depend on it.
#include <atomic>
#include <cstdint>
#include <memory>

namespace granflow {

class ChunkQueue {
 public:
  /// Chunks [0, chunks) in `threads` contiguous shares. Not thread-safe: call outside the
  /// parallel region.
  void reset(int chunks, int threads) {
    if (threads > capacity_) {
      shares_ = std::make_unique<Share[]>(threads);
      capacity_ = threads;
    }
    threads_ = threads;
    for (int t = 0; t < threads; ++t) {
      const auto b = static_cast<std::uint64_t>(static_cast<std::int64_t>(chunks) * t / threads);
      const auto e =
          static_cast<std::uint64_t>(static_cast<std::int64_t>(chunks) * (t + 1) / threads);
      shares_[t].range.store(b | e << 32, std::memory_order_relaxed);
    }
  }

  /// The next chunk for thread `tid`, or −1 when every chunk has been taken.
  int next(int tid) {
    int c = take(tid, false);
    for (int k = 1; c < 0 && k < threads_; ++k) c = take((tid + k) % threads_, true);
    return c;
  }

 private:
  struct alignas(64) Share {
    std::atomic<std::uint64_t> range{0};  // begin | end << 32, the chunks not yet taken
  };

  int take(int t, bool from_back) {
    std::atomic<std::uint64_t>& r = shares_[t].range;
    std::uint64_t v = r.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint64_t b = v & 0xffffffffu, e = v >> 32;
      if (b >= e) return -1;
      const std::uint64_t taken = from_back ? b | (e - 1) << 32 : (b + 1) | e << 32;
      if (r.compare_exchange_weak(v, taken, std::memory_order_acq_rel, std::memory_order_relaxed))
        return static_cast<int>(from_back ? e - 1 : b);
    }
  }

  std::unique_ptr<Share[]> shares_;
  int capacity_ = 0, threads_ = 0;
};

}  // namespace granflow

// ChunkQueue: every chunk is handed out exactly once, a thread takes its own share in order,
// and a thread that is done takes the others' chunks from the back.
#include "granflow/core/chunk_queue.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <vector>

namespace granflow {

TEST(ChunkQueue, OneThreadTakesEveryChunkInOrder) {
  ChunkQueue q;
  q.reset(7, 1);
  for (int c = 0; c < 7; ++c) EXPECT_EQ(q.next(0), c);
  EXPECT_EQ(q.next(0), -1);
}

TEST(ChunkQueue, AThreadDoneEarlyTakesTheOthersLastChunks) {
  ChunkQueue q;
  q.reset(10, 2);  // shares [0, 5) and [5, 10)
  EXPECT_EQ(q.next(1), 5);
  for (int c = 0; c < 5; ++c) EXPECT_EQ(q.next(0), c);
  EXPECT_EQ(q.next(0), 9);  // thread 0 is done: thread 1's last chunk
  EXPECT_EQ(q.next(1), 6);  // thread 1 goes on from its front
  EXPECT_EQ(q.next(0), 8);
  EXPECT_EQ(q.next(1), 7);
  EXPECT_EQ(q.next(0), -1);
  EXPECT_EQ(q.next(1), -1);
}

TEST(ChunkQueue, EveryChunkOnceUnderContention) {
  ChunkQueue q;
  constexpr int kChunks = 5000, kThreads = 4;
  for (int round = 0; round < 20; ++round) {
    q.reset(kChunks, kThreads);
    std::vector<int> taken(kChunks, 0);
    std::atomic<int> work{0};
#pragma omp parallel num_threads(kThreads)
    {
      const int tid = omp_get_thread_num();
      for (int c = q.next(tid); c >= 0; c = q.next(tid)) {
#pragma omp atomic
        ++taken[c];
        if (tid == 0)  // a slow thread, so that the others steal from it
          for (int k = 0; k < 200; ++k) work.fetch_add(1, std::memory_order_relaxed);
      }
    }
    for (int c = 0; c < kChunks; ++c) ASSERT_EQ(taken[c], 1) << "chunk " << c;
  }
}

}  // namespace granflow

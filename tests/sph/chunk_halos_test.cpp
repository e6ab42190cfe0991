// core/chunk_halos.hpp as the SPH pair loops use it: halo ranges, their offsets, and the first
// chunk whose halo reaches each chunk.
#include "granflow/core/chunk_halos.hpp"

#include <gtest/gtest.h>

#include <vector>

using granflow::ChunkHalos;

TEST(SphChunkHalos, RangesOffsetsAndSources) {
  // Four chunks of rows [0,3) [3,6) [6,9) [9,12); chunk 0 reaches row 7, chunk 1 none beyond
  // itself, chunk 2 row 10, chunk 3 nothing (the last).
  const std::vector<std::int64_t> rows{0, 3, 6, 9, 12}, reach{8, 6, 11, 12};
  ChunkHalos h;
  h.build(rows, reach);
  EXPECT_EQ(h.end, (std::vector<std::int64_t>{8, 6, 11, 12}));
  EXPECT_EQ(h.at, (std::vector<std::int64_t>{0, 5, 5, 7, 7}));  // halo sizes 5, 0, 2, 0
  EXPECT_EQ(h.size(), 7);
  // Chunk 0: none before it; chunk 1: chunk 0 reaches it; chunk 2: chunk 0 (row 6, 7);
  // chunk 3: chunk 2 (rows 9, 10), chunk 0 and 1 do not.
  EXPECT_EQ(h.first_source, (std::vector<int>{0, 0, 0, 2}));
}

TEST(SphChunkHalos, NoRows) {
  ChunkHalos h;
  h.build({0, 0}, {0});
  EXPECT_EQ(h.size(), 0);
  EXPECT_EQ(h.first_source, (std::vector<int>{0}));
}

// tapered_chunk_rows: the chunks cover the rows once, in order; each half tapers to a half
// and two quarter chunks; two equal halves give ChunkQueue's two shares exactly.
#include "granflow/core/chunk_layout.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace granflow {

namespace {

std::vector<std::int64_t> lengths(const std::vector<std::int64_t>& rows) {
  std::vector<std::int64_t> l;
  for (std::size_t c = 0; c + 1 < rows.size(); ++c) l.push_back(rows[c + 1] - rows[c]);
  return l;
}

}  // namespace

TEST(ChunkLayout, CoversEveryRowOnceInOrder) {
  for (std::int64_t n : {1, 2, 3, 100, 1023, 1024, 2047, 2048, 6612, 13506, 100001}) {
    std::vector<std::int64_t> rows;
    tapered_chunk_rows(n, 512, rows);
    ASSERT_GE(rows.size(), 2u) << n;
    EXPECT_EQ(rows.front(), 0) << n;
    EXPECT_EQ(rows.back(), n) << n;
    for (std::size_t c = 0; c + 1 < rows.size(); ++c)
      EXPECT_LT(rows[c], rows[c + 1]) << "n " << n << " chunk " << c;
  }
  std::vector<std::int64_t> none;
  tapered_chunk_rows(0, 512, none);
  EXPECT_EQ(none, (std::vector<std::int64_t>{0, 0}));  // one empty chunk
}

TEST(ChunkLayout, EachHalfEndsInAHalfAndTwoQuarterChunks) {
  // 6612 rows (the 2D collapse): halves of 3306, each 5 chunks of 558-559 and 256, 128, 128.
  std::vector<std::int64_t> rows;
  tapered_chunk_rows(6612, 512, rows);
  const std::vector<std::int64_t> l = lengths(rows);
  ASSERT_EQ(l.size(), 16u);
  for (int half = 0; half < 2; ++half) {
    for (int c = 0; c < 5; ++c) {
      EXPECT_GE(l[8 * half + c], 558);
      EXPECT_LE(l[8 * half + c], 559);
    }
    EXPECT_EQ(l[8 * half + 5], 256);
    EXPECT_EQ(l[8 * half + 6], 128);
    EXPECT_EQ(l[8 * half + 7], 128);
  }
  EXPECT_EQ(rows[8], 3306);  // chunk 8, the second share's first, starts the second half
}

TEST(ChunkLayout, HalvesTooShortToTaperAreCutEqually) {
  std::vector<std::int64_t> rows;
  tapered_chunk_rows(2000, 512, rows);  // halves of 1000 < 2 × 512: two chunks of 500 each
  EXPECT_EQ(rows, (std::vector<std::int64_t>{0, 500, 1000, 1500, 2000}));
}

}  // namespace granflow

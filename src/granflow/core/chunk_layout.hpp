#pragma once
// How a threaded loop over rows is cut into chunks (handed out by ChunkQueue): equal chunks,
// or equal chunks that taper at the end of each half of the rows.
#include <algorithm>
#include <cstdint>
#include <vector>

namespace granflow {

/// How many chunks of about `chunk_rows` rows `rows` rows make (at least one).
inline std::int64_t chunk_count(std::int64_t rows, std::int64_t chunk_rows) {
  return std::max<std::int64_t>(1, (rows + chunk_rows / 2) / chunk_rows);
}

/// The first row of chunk c of `chunks` equal chunks (c = chunks: one past the last row).
inline std::int64_t chunk_row(std::int64_t rows, std::int64_t chunks, std::int64_t c) {
  return rows * c / chunks;
}

/// The chunks' first rows, then `rows`, in `out`: each half of the rows in equal chunks of
/// about `chunk_rows`, except its last `chunk_rows`, cut in a half and two quarters (a half
/// shorter than 2 × chunk_rows is not tapered). ChunkQueue then gives each of two threads one
/// half; each ends, or steals from the other's back, on small chunks, so the first to finish
/// waits for a quarter chunk instead of up to a whole one. A function of the rows alone (not
/// of the threads), so that sums made chunk by chunk are the same on any number of threads.
inline void tapered_chunk_rows(std::int64_t rows, std::int64_t chunk_rows,
                               std::vector<std::int64_t>& out) {
  out.assign(1, 0);
  for (int half = 0; half < 2; ++half) {
    const std::int64_t lo = rows * half / 2, hi = rows * (half + 1) / 2;
    if (hi == lo) continue;  // fewer than two rows
    const bool taper = hi - lo >= 2 * chunk_rows;
    const std::int64_t body = taper ? hi - lo - chunk_rows : hi - lo;
    const std::int64_t nb = chunk_count(body, chunk_rows);
    for (std::int64_t c = 1; c <= nb; ++c) out.push_back(lo + chunk_row(body, nb, c));
    if (taper)
      for (const std::int64_t end : {hi - chunk_rows / 2, hi - chunk_rows / 4, hi})
        out.push_back(end);
  }
  if (out.size() == 1) out.push_back(0);  // no rows: one empty chunk
}

}  // namespace granflow

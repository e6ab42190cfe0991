#pragma once
// The halos of a half list cut into chunks of rows. Chunk c computes the pairs of its rows
// [rows[c], rows[c + 1]) and adds each pair's reaction on a later row j to row j itself when j
// is in the chunk, to the chunk's halo when it is beyond (rows [rows[c + 1], end[c])). Once
// every chunk is done, each row adds the halos that reach it in chunk order, so that its sums
// are the same whichever thread ran which chunk, and on any number of threads.
#include <algorithm>
#include <cstdint>
#include <vector>

namespace granflow {

struct ChunkHalos {
  std::vector<std::int64_t> end;  // one past the last row chunk c's halo covers (≥ rows[c + 1])
  std::vector<std::int64_t> at;   // chunk c's halo entries are [at[c], at[c + 1]); at[C] = total
  std::vector<int> first_source;  // the first chunk whose halo reaches chunk c (c if none)

  /// From the chunks' first rows (`rows`, C + 1 entries) and, per chunk, one past the largest
  /// row its pairs touch (`reach`, at least rows[c + 1]).
  void build(const std::vector<std::int64_t>& rows, const std::vector<std::int64_t>& reach) {
    const auto nc = static_cast<std::int64_t>(rows.size()) - 1;
    end.assign(reach.begin(), reach.begin() + nc);
    at.resize(nc + 1);
    at[0] = 0;
    for (std::int64_t c = 0; c < nc; ++c) at[c + 1] = at[c] + (end[c] - rows[c + 1]);
    // The first chunk whose halo reaches chunk c: a binary search in the running maximum of
    // the halo ends (chunks in between that do not reach it add nothing).
    running_.resize(nc);
    for (std::int64_t c = 0; c < nc; ++c)
      running_[c] = std::max(end[c], c > 0 ? running_[c - 1] : 0);
    first_source.resize(nc);
    for (std::int64_t c = 0; c < nc; ++c)
      first_source[c] = static_cast<int>(
          std::upper_bound(running_.begin(), running_.begin() + c, rows[c]) - running_.begin());
  }
  std::int64_t size() const { return at.empty() ? 0 : at.back(); }

 private:
  std::vector<std::int64_t> running_;
};

}  // namespace granflow

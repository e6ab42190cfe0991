#pragma once
// The Verlet list of a DEM system in CSR layout, with each contact's history in an array
// parallel to it (LAMMPS FixNeighHistory's idea), and the previous list, from which a build
// carries each pair's history over by partner id: a contact keeps its springs across list
// builds, particle reorders and periodic wraps.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "granflow/core/binary_io.hpp"
#include "granflow/core/chunk_layout.hpp"
#include "granflow/core/chunk_queue.hpp"
#include "granflow/dem/contact/number.hpp"
#include "granflow/dem/shape/warm_start.hpp"

namespace granflow::dem {

template <int D>
class ContactList {
 public:
  std::vector<std::uint32_t> offsets;  // row i's entries: [offsets[i], offsets[i + 1])
  std::vector<std::uint32_t> nbr;      // each entry's partner (index)
  std::vector<std::uint32_t> nbr_id;   // each entry's partner (stable id)
  std::vector<ContactHistory<D>> hist;
  std::vector<WarmStart> warm;  // shaped grains only (keep_warm_starts), parallel to hist

  /// Whether the list keeps (and carries over) a warm start per entry.
  void keep_warm_starts(bool on) { with_warm_ = on; }

  /// Whether the list has the rows of n particles.
  bool covers(std::size_t n) const { return offsets.size() == n + 1; }
  /// No list, and none to carry history from (particles were removed).
  void clear() {
    offsets.clear();
    old_offsets_.clear();
  }
  /// Makes the list of n particles' rows the previous one, whose history the next build
  /// carries over (none if it does not cover n particles).
  void retire(std::size_t n) {
    const bool have_old = covers(n);
    std::swap(offsets, old_offsets_);
    std::swap(nbr_id, old_nbr_id_);
    std::swap(hist, old_hist_);
    std::swap(warm, old_warm_);
    if (!have_old) old_offsets_.clear();
  }
  /// Makes the given rows the previous list (a domain decomposition's particles, each with all
  /// its pairs): `offsets` over the rows, the partners' ids, their histories and warm starts
  /// (may be empty: none).
  void adopt_previous(std::vector<std::uint32_t>&& offsets_in, std::vector<std::uint32_t>&& ids,
                      std::vector<ContactHistory<D>>&& h, std::vector<WarmStart>&& w) {
    old_offsets_ = std::move(offsets_in);
    old_nbr_id_ = std::move(ids);
    old_hist_ = std::move(h);
    old_warm_ = std::move(w);
    if (with_warm_ && old_warm_.size() != old_hist_.size()) old_warm_.assign(old_hist_.size(), {});
    offsets.clear();
  }
  /// The list of rows 0 … n−1: partners(i, f) calls f(j) for each partner j of row i, in
  /// order. Row i was row prev_index[i] of the previous list; id[i] is its stable id. `half`:
  /// each pair is in one row only, so a carried pair may come from the partner's row, seen
  /// from there. On several threads, chunks of rows (a quarter of the force loop's: they need
  /// no halo, and finer ones even out the threads' ends) are built into parts and copied into
  /// place in order: the list one thread builds.
  template <class Partners>
  void build(std::size_t n, const std::vector<std::uint32_t>& id,
             const std::vector<std::uint32_t>& prev_index, bool half, int threads,
             std::int64_t chunk_rows, Partners&& partners);
  /// The history of the pair (a, b) at indices ia and ib, as seen from a (zero if none).
  ContactHistory<D> history(std::size_t ia, std::uint32_t a, std::size_t ib,
                            std::uint32_t b) const {
    if (offsets.empty()) return {};
    for (std::uint32_t k = offsets[ia]; k < offsets[ia + 1]; ++k)
      if (nbr_id[k] == b) return hist[k];
    for (std::uint32_t k = offsets[ib]; k < offsets[ib + 1]; ++k)
      if (nbr_id[k] == a) {
        ContactHistory<D> h = hist[k];
        h.xi = -h.xi;
        h.mk = -h.mk;
        return h;
      }
    return {};
  }
  /// No list, none to carry history from, and no memory kept for one (a rank's share about to
  /// be replaced by another).
  void release() {
    clear();
    for (auto* v : {&nbr, &nbr_id, &old_nbr_id_}) v->clear();
    hist.clear();
    old_hist_.clear();
    warm.clear();
    old_warm_.clear();
    shrink_memory();
  }
  /// Gives back the capacity beyond what the arrays hold (after a domain decomposition keeps a
  /// share of a whole system's list).
  void shrink_memory() {
    for (auto* v : {&offsets, &nbr, &nbr_id, &old_offsets_, &old_nbr_id_}) v->shrink_to_fit();
    hist.shrink_to_fit();
    old_hist_.shrink_to_fit();
    warm.shrink_to_fit();
    old_warm_.shrink_to_fit();
    parts_.clear();
    parts_.shrink_to_fit();
  }
  std::size_t memory_bytes() const {
    auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
    std::size_t s =
        b(offsets) + b(nbr) + b(nbr_id) + b(old_offsets_) + b(old_nbr_id_) + b(hist) + b(old_hist_);
    s += b(warm) + b(old_warm_);
    for (const Part& q : parts_) s += b(q.nbr) + b(q.nbr_id) + b(q.hist) + b(q.warm);
    return s;
  }
  void save(BinaryWriter& out) const {
    out.put(offsets);
    out.put(nbr);
    out.put(nbr_id);
    out.put(hist);
    if (with_warm_) out.put(warm);  // absent for spheres: their format stays as it was
  }
  void load(BinaryReader& in) {
    in.get(offsets);
    in.get(nbr);
    in.get(nbr_id);
    in.get(hist);
    if (with_warm_) in.get(warm);
  }

 private:
  std::vector<std::uint32_t> old_offsets_, old_nbr_id_;
  std::vector<ContactHistory<D>> old_hist_;
  std::vector<WarmStart> old_warm_;
  bool with_warm_ = false;
  // The rows of one chunk in a threaded build, before they are copied into place.
  struct Part {
    std::vector<std::uint32_t> nbr, nbr_id;
    std::vector<ContactHistory<D>> hist;
    std::vector<WarmStart> warm;
    std::size_t start = 0;
  };
  std::vector<Part> parts_;
  ChunkQueue queue_;
};

template <int D>
template <class Partners>
void ContactList<D>::build(std::size_t n, const std::vector<std::uint32_t>& id,
                           const std::vector<std::uint32_t>& prev_index, bool half, int threads,
                           std::int64_t chunk_rows, Partners&& partners) {
  const auto ni = static_cast<std::int64_t>(n);
  const bool carry = !old_offsets_.empty();
  const bool warm_starts = with_warm_;
  // The history (and warm start) of pair (i, j) from the previous list, found by partner id.
  auto carried = [&](std::uint32_t i, std::uint32_t j, WarmStart& w) GRANFLOW_DEM_INLINE_LAMBDA {
    ContactHistory<D> h{};
    w = WarmStart{};
    if (!carry) return h;
    const std::uint32_t oi = prev_index[i];
    for (std::uint32_t q = old_offsets_[oi]; q < old_offsets_[oi + 1]; ++q)
      if (old_nbr_id_[q] == id[j]) {
        if (warm_starts) w = old_warm_[q];
        return old_hist_[q];
      }
    if (half) {
      // In a half list the pair may have been stored in j's row, seen from j: negate.
      const std::uint32_t oj = prev_index[j];
      for (std::uint32_t q = old_offsets_[oj]; q < old_offsets_[oj + 1]; ++q)
        if (old_nbr_id_[q] == id[i]) {
          h.xi = -old_hist_[q].xi;
          h.mk = -old_hist_[q].mk;
          if (warm_starts) w = warm_start_from_partner<D>(old_warm_[q]);
          break;
        }
    }
    return h;
  };
  // Rows [lo, hi) appended to (to_nbr, to_ids, to_hist, to_warm) from empty; each row's end,
  // counted from their start, in offsets.
  auto append_rows = [&](std::int64_t lo, std::int64_t hi, std::vector<std::uint32_t>& to_nbr,
                         std::vector<std::uint32_t>& to_ids,
                         std::vector<ContactHistory<D>>& to_hist, std::vector<WarmStart>& to_warm) {
    to_nbr.clear();
    to_ids.clear();
    to_hist.clear();
    to_warm.clear();
    for (std::int64_t i = lo; i < hi; ++i) {
      const auto row = static_cast<std::uint32_t>(i);
      partners(row, [&](std::uint32_t j) {
        to_nbr.push_back(j);
        to_ids.push_back(id[j]);
        WarmStart w;
        to_hist.push_back(carried(row, j, w));
        if (warm_starts) to_warm.push_back(w);
      });
      offsets[i + 1] = static_cast<std::uint32_t>(to_nbr.size());
    }
  };
  offsets.resize(n + 1);
  offsets[0] = 0;
  if (threads == 1) {
    append_rows(0, ni, nbr, nbr_id, hist, warm);
    return;
  }
  const std::int64_t nc = 4 * chunk_count(ni, chunk_rows);
  parts_.resize(nc);
  queue_.reset(static_cast<int>(nc), threads);
#pragma omp parallel num_threads(threads)
  {
    const int tid = omp_get_thread_num();
    for (int c = queue_.next(tid); c >= 0; c = queue_.next(tid)) {
      Part& part = parts_[c];
      append_rows(chunk_row(ni, nc, c), chunk_row(ni, nc, c + 1), part.nbr, part.nbr_id, part.hist,
                  part.warm);
    }
#pragma omp barrier
#pragma omp single
    {
      std::size_t total = 0;
      for (Part& q : parts_) {
        q.start = total;
        total += q.nbr.size();
      }
      nbr.resize(total);
      nbr_id.resize(total);
      hist.resize(total);
      warm.resize(warm_starts ? total : 0);
    }
#pragma omp for schedule(static)
    for (std::int64_t c = 0; c < nc; ++c) {
      const Part& part = parts_[c];
      const auto start = static_cast<std::uint32_t>(part.start);
      for (std::int64_t i = chunk_row(ni, nc, c); i < chunk_row(ni, nc, c + 1); ++i)
        offsets[i + 1] += start;
      std::copy(part.nbr.begin(), part.nbr.end(), nbr.begin() + start);
      std::copy(part.nbr_id.begin(), part.nbr_id.end(), nbr_id.begin() + start);
      std::copy(part.hist.begin(), part.hist.end(), hist.begin() + start);
      if (warm_starts) std::copy(part.warm.begin(), part.warm.end(), warm.begin() + start);
    }
  }
}

}  // namespace granflow::dem

// DemSystem::load_state_share: a rank's share of a whole system's checkpoint, read field by
// field from the stream, so that a restart on several ranks never holds the whole system's
// particles, ids, histories or list, only a bit per particle (docs/parallel.md Memory);
// DemSystem::scan_state, where the positions and radii lie that a set-up by bricks cuts by
// before each rank reads its share.
#include <type_traits>

#include "granflow/dem/dem_system.hpp"

namespace granflow::dem {

namespace {

/// Which of a whole system's particles (by their index in the file) a rank keeps, a bit each,
/// and a kept one's place among the kept (its index in the rank's arrays), from a count per 64.
class KeptSet {
 public:
  explicit KeptSet(std::uint64_t n) : bits_(n / 64 + 1, 0), size_(n) {}
  std::uint64_t size() const { return size_; }
  void keep(std::uint64_t k) { bits_[k / 64] |= std::uint64_t{1} << (k % 64); }
  bool kept(std::uint64_t k) const { return k < size_ && (bits_[k / 64] >> (k % 64) & 1u) != 0; }
  /// Counts the kept (after the last keep, before place); returns their number.
  std::uint64_t count() {
    before_.resize(bits_.size());
    std::uint64_t seen = 0;
    for (std::size_t w = 0; w < bits_.size(); ++w) {
      before_[w] = seen;
      seen += static_cast<std::uint64_t>(__builtin_popcountll(bits_[w]));
    }
    return seen;
  }
  std::uint32_t place(std::uint64_t k) const {
    const std::uint64_t below = bits_[k / 64] & ((std::uint64_t{1} << (k % 64)) - 1);
    return static_cast<std::uint32_t>(before_[k / 64] + __builtin_popcountll(below));
  }

 private:
  std::vector<std::uint64_t> bits_, before_;
  std::uint64_t size_;
};

/// One array of the stream read at nondecreasing indices, a chunk at a time, beside other such
/// arrays of the same stream (each refill seeks to its own place): the list's rows and
/// partners and the rows' ids, side by side, none held whole.
template <class T>
class ArrayCursor {
 public:
  /// The array of `size` elements whose values start at `data`.
  ArrayCursor(BinaryReader& in, std::streampos data, std::uint64_t size)
      : in_(in), data_(data), size_(size) {}
  const T& at(std::uint64_t k) {
    if (k >= size_) throw RunError("checkpoint is damaged: its list does not cover its particles");
    if (k < first_ || k >= first_ + chunk_.size()) {
      constexpr std::uint64_t kChunk = 1 << 14;
      first_ = k;
      chunk_.resize(static_cast<std::size_t>(std::min(kChunk, size_ - k)));
      in_.seek(data_ + static_cast<std::streamoff>(k * sizeof(T)));
      in_.get_elements(chunk_.data(), chunk_.size());
    }
    return chunk_[k - first_];
  }

 private:
  BinaryReader& in_;
  std::streampos data_;
  std::uint64_t size_, first_ = 0;
  std::vector<T> chunk_;
};

/// Where the values of the next vector in the stream start and how many it holds; the stream
/// is left past it.
template <class T>
std::uint64_t locate_vector(BinaryReader& in, std::streampos& data) {
  const auto n = in.get<std::uint64_t>();
  if (n > (std::uint64_t{1} << 40) / sizeof(T)) throw RunError("checkpoint is damaged");
  data = in.position();
  in.seek(data + static_cast<std::streamoff>(n * sizeof(T)));
  return n;
}

/// The elements of a vector in the stream whose group of `per` (a particle's) is kept.
template <class T>
void get_kept(BinaryReader& in, const KeptSet& keep, std::size_t per, std::vector<T>& to) {
  const std::uint64_t n = in.get_each<T>([&](std::uint64_t k, const T& v) {
    if (keep.kept(k / per)) to.push_back(v);
  });
  if (n != keep.size() * per) throw RunError("checkpoint does not match the case's walls");
}

/// Reads past a vector in the stream.
template <class T>
void skip_vector(BinaryReader& in) {
  in.get_each<T>([](std::uint64_t, const T&) {});
}

}  // namespace

template <int D>
void DemSystem<D>::load_state_share(BinaryReader& in, const ShareChoice<D>& choice, Particles<D>& p,
                                    std::vector<ContactHistory<D>>& wall_hist,
                                    PairHistories<D>& pairs) {
  load_clock_state(in);  // its list_valid ignored: the list is built anew from the carried pairs
  p = Particles<D>{};
  // The positions: swept for the cuts (as often as they need), then read once more for the
  // choice, never held whole.
  const std::streampos positions = in.position();
  const auto n = in.get<std::uint64_t>();
  if (choice.cut)
    choice.cut([&](const std::function<void(const Vec<D>&)>& f) {
      in.seek(positions);
      in.get_each<Vec<D>>([&](std::uint64_t, const Vec<D>& x) { f(x); });
    });
  in.seek(positions);
  KeptSet keep(n);
  in.get_each<Vec<D>>([&](std::uint64_t k, const Vec<D>& x) {
    if (!choice.keeps(x)) return;
    keep.keep(k);
    p.x.push_back(x);
  });
  const std::size_t kept = static_cast<std::size_t>(keep.count());
  std::streampos ids;  // where every particle's id lies, for the pairs' partners
  p.for_each_field([&](auto& a) {
    using T = typename std::decay_t<decltype(a)>::value_type;
    if (static_cast<void*>(&a) == static_cast<void*>(&p.x)) return;  // read above
    if (static_cast<void*>(&a) == static_cast<void*>(&p.id))
      ids = in.position() + std::streamoff(sizeof(std::uint64_t));
    a.reserve(kept);
    const std::uint64_t m = in.get_each<T>([&](std::uint64_t k, const T& v) {
      if (keep.kept(k)) a.push_back(v);
    });
    if (m != n) throw RunError("checkpoint is damaged: its particle arrays differ");
  });
  for (auto m : p.mat)
    if (m >= materials_.size()) throw RunError("checkpoint names an unknown DEM material");

  // The list: each pair once, in a row; a pair goes to the rank of either particle, seen from
  // each kept one (negated from the partner's side), as owned_pair_histories gives them.
  // Its rows' offsets, the partners' indices and ids, the histories, warm starts and the rows'
  // ids are read side by side (ArrayCursor), none held whole; only the pairs with a history to
  // carry are kept (owned_pair_histories: the others start at zero).
  in.expect_tag("dem_lists");
  std::streampos offsets_data, partners_data, partner_ids_data, hist_data, warm_data;
  const std::uint64_t rows = locate_vector<std::uint32_t>(in, offsets_data);
  if (rows != n + 1 && rows != 0)
    throw RunError("checkpoint is damaged: its list does not cover its particles");
  const std::uint64_t list = locate_vector<std::uint32_t>(in, partners_data);
  const bool warm_starts = shaped();
  if (locate_vector<std::uint32_t>(in, partner_ids_data) != list ||
      locate_vector<ContactHistory<D>>(in, hist_data) != list ||
      (warm_starts && locate_vector<WarmStart>(in, warm_data) != list))
    throw RunError("checkpoint is damaged: its list's arrays differ in length");
  const std::streampos after_list = in.position();
  ArrayCursor<std::uint32_t> offsets(in, offsets_data, rows), partner(in, partners_data, list),
      partner_id(in, partner_ids_data, list), id(in, ids, n);
  ArrayCursor<ContactHistory<D>> history(in, hist_data, list);
  ArrayCursor<WarmStart> warm_start(in, warm_data, warm_starts ? list : 0);
  struct Entry {
    std::uint32_t i, j;        // the row and the partner (indices in the file)
    std::uint32_t id_i, id_j;  // their ids
  };
  std::vector<Entry> entries;  // the carried list entries with a kept particle, in order
  std::vector<ContactHistory<D>> hist;
  std::vector<WarmStart> warm;
  std::uint64_t row = 0;
  for (std::uint64_t k = 0; k < list; ++k) {
    const std::uint32_t j = partner.at(k);
    if (rows == 0 || j >= n)
      throw RunError("checkpoint is damaged: its list names particles it does not hold");
    while (row + 1 < rows && k >= offsets.at(row + 1)) ++row;
    // Every entry read, kept or not: the ranks read in lockstep (SharedFileReading), each
    // keeping its own.
    const ContactHistory<D>& h = history.at(k);
    const WarmStart w = warm_starts ? warm_start.at(k) : WarmStart{};
    const std::uint32_t id_i = id.at(row), id_j = partner_id.at(k);
    if (!keep.kept(row) && !keep.kept(j)) continue;
    if (h.xi == Vec<D>{} && h.mk == Rot<D>{} && w == WarmStart{}) continue;  // a blank history
    entries.push_back({static_cast<std::uint32_t>(row), j, id_i, id_j});
    hist.push_back(h);
    if (warm_starts) warm.push_back(w);
  }
  in.seek(after_list);
  std::vector<std::uint32_t> count(kept, 0);
  for (const Entry& e : entries) {
    if (keep.kept(e.i)) ++count[keep.place(e.i)];
    if (keep.kept(e.j)) ++count[keep.place(e.j)];
  }
  pairs = PairHistories<D>{};
  pairs.offsets.assign(kept + 1, 0);
  for (std::size_t k = 0; k < kept; ++k) pairs.offsets[k + 1] = pairs.offsets[k] + count[k];
  std::vector<std::uint32_t> fill(pairs.offsets.begin(), pairs.offsets.end() - 1);
  pairs.partner.resize(pairs.offsets[kept]);
  pairs.hist.resize(pairs.offsets[kept]);
  if (warm_starts) pairs.warm.resize(pairs.offsets[kept]);
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const auto [i, j, id_i, id_j] = entries[e];
    if (keep.kept(i)) {
      const std::uint32_t q = fill[keep.place(i)]++;
      pairs.partner[q] = id_j;
      pairs.hist[q] = hist[e];
      if (warm_starts) pairs.warm[q] = warm[e];
    }
    if (keep.kept(j)) {
      const std::uint32_t q = fill[keep.place(j)]++;
      pairs.partner[q] = id_i;
      pairs.hist[q].xi = -hist[e].xi;
      pairs.hist[q].mk = -hist[e].mk;
      if (warm_starts) pairs.warm[q] = warm_start_from_partner<D>(warm[e]);
    }
  }

  skip_vector<Vec<D>>(in);  // the build positions: the list is built anew
  wall_hist.clear();
  wall_hist.reserve(kept * walls_.count());
  get_kept(in, keep, static_cast<std::size_t>(walls_.count()), wall_hist);
  if (D == 3 && shaped()) skip_vector<Orientation<D>>(in);
  check_periodic_state(in);
}

template <int D>
double DemSystem<D>::scan_state(BinaryReader& in, StateOnDisk<D>* places, bool to_end) {
  load_clock_state(in);
  Particles<D> p;  // its fields' order and types only
  double mass = 0.0;
  std::uint64_t n = 0;
  p.for_each_field([&](auto& a) {
    using T = typename std::decay_t<decltype(a)>::value_type;
    const void* field = &a;
    // Where the positions' and radii's values start (after their counts).
    if (places && field == &p.x) places->x_data = in.position() + std::streamoff(8);
    if (places && field == &p.r) places->r_data = in.position() + std::streamoff(8);
    const std::uint64_t m = in.get_each<T>([&](std::uint64_t, const T& v) {
      if constexpr (std::is_same_v<T, double>)
        if (field == &p.m) mass += v;  // as a loop over the whole system's masses sums them
      if constexpr (std::is_same_v<T, std::uint8_t>)
        if (field == &p.mat && v >= materials_.size())
          throw RunError("checkpoint names an unknown DEM material");
    });
    if (field == &p.x) n = m;  // the first field
    if (m != n) throw RunError("checkpoint is damaged: its particle arrays differ");
  });
  if (places) places->count = n;
  if (!to_end) return mass;
  // The rest as load_state_share reads it, with the same checks.
  in.expect_tag("dem_lists");
  const std::uint64_t rows = in.get_each<std::uint32_t>([](std::uint64_t, std::uint32_t) {});
  if (rows != n + 1 && rows != 0)
    throw RunError("checkpoint is damaged: its list does not cover its particles");
  in.get_each<std::uint32_t>([&](std::uint64_t, std::uint32_t j) {
    if (rows == 0 || j >= n)
      throw RunError("checkpoint is damaged: its list names particles it does not hold");
  });
  skip_vector<std::uint32_t>(in);
  skip_vector<ContactHistory<D>>(in);
  if (shaped()) skip_vector<WarmStart>(in);
  skip_vector<Vec<D>>(in);
  const std::uint64_t walls = in.get_each<ContactHistory<D>>([](std::uint64_t, const auto&) {});
  if (walls != n * walls_.count()) throw RunError("checkpoint does not match the case's walls");
  if (D == 3 && shaped()) skip_vector<Orientation<D>>(in);
  check_periodic_state(in);
  return mass;
}

template void DemSystem<2>::load_state_share(BinaryReader&, const ShareChoice<2>&, Particles<2>&,
                                             std::vector<ContactHistory<2>>&, PairHistories<2>&);
template void DemSystem<3>::load_state_share(BinaryReader&, const ShareChoice<3>&, Particles<3>&,
                                             std::vector<ContactHistory<3>>&, PairHistories<3>&);
template double DemSystem<2>::scan_state(BinaryReader&, StateOnDisk<2>*, bool);
template double DemSystem<3>::scan_state(BinaryReader&, StateOnDisk<3>*, bool);

}  // namespace granflow::dem

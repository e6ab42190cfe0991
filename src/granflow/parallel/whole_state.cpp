// Compiled with MPI only (GRANFLOW_HAS_MPI).
#if GRANFLOW_HAS_MPI
#include "granflow/parallel/whole_state.hpp"

#include <type_traits>

#include "granflow/parallel/id_order.hpp"

namespace granflow::parallel {

namespace {

/// The list arrays (ContactList::save's) on rank 0, from every rank's pair histories, the rows
/// in the order of the ids.
template <int D>
void write_pairs_by_id(BinaryWriter& out, const dem::DemSystem<D>& s, const IdOrder& order,
                       bool root) {
  // ContactList::save of the half list by index: each pair once, in the row of its lower id,
  // the partner's index its place in the order of the ids (a partner that no rank holds
  // dropped), each row's pairs in the order its owner keeps them.
  BinaryWriter* to = root ? &out : nullptr;
  const std::vector<std::uint32_t>& id = s.particles().id;
  const dem::PairHistories<D> pairs = s.owned_pair_histories();
  const auto kept = [&](std::uint32_t i, std::uint32_t e) {
    return pairs.partner[e] > id[i] && order.exists(pairs.partner[e]);
  };
  // Each row's kept entries, counted once for the total and the offsets.
  std::vector<std::uint32_t> row_kept(pairs.offsets.size() - 1, 0);
  for (std::uint32_t i = 0; i < row_kept.size(); ++i)
    for (std::uint32_t e = pairs.offsets[i]; e < pairs.offsets[i + 1]; ++e)
      row_kept[i] += kept(i, e);
  const auto kept_in_row = [&](std::uint32_t i) { return row_kept[i]; };
  const std::uint64_t entries = order.sum_on_root(kept_in_row);
  // A per-entry array: its count, then each kept entry's value(e), rows in the order of the ids.
  const auto write_kept = [&](auto value) {
    using T = decltype(value(std::uint32_t{0}));
    if (root) out.put<std::uint64_t>(entries);
    order.write<T>(to, [&](std::uint32_t i, std::vector<T>& v) {
      for (std::uint32_t e = pairs.offsets[i]; e < pairs.offsets[i + 1]; ++e)
        if (kept(i, e)) v.push_back(value(e));
    });
  };
  // The offsets: 0, then each row's running sum of kept entries.
  if (root) {
    out.put<std::uint64_t>(order.total() + 1);
    out.put<std::uint32_t>(0);
  }
  std::uint32_t running = 0;
  order.write<std::uint32_t>(
      to, [&](std::uint32_t i, std::vector<std::uint32_t>& v) { v.push_back(kept_in_row(i)); },
      [&](std::vector<std::uint32_t>& counts) {
        for (std::uint32_t& c : counts) c = running += c;
      });
  write_kept(
      [&](std::uint32_t e) { return static_cast<std::uint32_t>(order.place(pairs.partner[e])); });
  write_kept([&](std::uint32_t e) { return pairs.partner[e]; });
  write_kept([&](std::uint32_t e) { return pairs.hist[e]; });
  if (s.shaped()) write_kept([&](std::uint32_t e) { return pairs.warm[e]; });
}

}  // namespace

template <int D>
void write_whole_state(BinaryWriter& out, const dem::DemSystem<D>& s, MPI_Comm comm) {
  // The plain format of the whole system, sorted by id (DemSystem::write_state's layout),
  // written on rank 0 one window of ids at a time (IdOrder): no rank holds the whole system's
  // ids, their order or an array of the whole system (the file itself is streamed).
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const bool root = rank == 0;
  BinaryWriter* to = root ? &out : nullptr;
  const dem::Particles<D>& p = s.particles();
  const std::size_t no = s.owned();
  const IdOrder order(comm, p.id.data(), no);
  // An array of `width` entries per particle, in the order of the ids.
  const auto write_by_id = [&](const auto* local, std::size_t width) {
    using T = std::remove_cvref_t<decltype(*local)>;
    if (root) out.put<std::uint64_t>(order.total() * width);
    order.write<T>(to, [&](std::uint32_t i, std::vector<T>& v) {
      v.insert(v.end(), local + i * width, local + (i + 1) * width);
    });
  };
  if (root) s.write_state_head(out, false, true);
  p.for_each_field([&](const auto& a) { write_by_id(a.data(), 1); });
  if (root) out.tag("dem_lists");
  write_pairs_by_id(out, s, order, root);
  write_by_id(p.x.data(), 1);  // the build positions: any (the list is not valid)
  write_by_id(s.wall_histories(0), static_cast<std::size_t>(s.walls().count()));
  if (D == 3 && s.shaped()) write_by_id(p.q.data(), 1);  // the build orientations: any
  if (root) s.write_state_tail(out);
}

template void write_whole_state<2>(BinaryWriter&, const dem::DemSystem<2>&, MPI_Comm);
template void write_whole_state<3>(BinaryWriter&, const dem::DemSystem<3>&, MPI_Comm);

}  // namespace granflow::parallel
#endif  // GRANFLOW_HAS_MPI

// Built with MPI only (GRANFLOW_HAS_MPI).
#if GRANFLOW_HAS_MPI
#include "granflow/parallel/dem_domain.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>

#include "granflow/core/error.hpp"
#include "granflow/parallel/particle_records.hpp"

namespace granflow::parallel {

namespace {

/// The state a ghost is refreshed with every step: after the drift, what the force needs.
template <int D>
constexpr std::size_t kStateBytes = sizeof(Vec<D>) * 2 + sizeof(Rot<D>) +
                                    sizeof(dem::Orientation<D>);

/// Sends out[r] to each rank r and returns what each rank sent here, concatenated in rank
/// order (`from`: the byte counts).
std::vector<char> exchange(MPI_Comm comm, const std::vector<std::vector<char>>& out,
                           std::vector<int>& from) {
  const int size = static_cast<int>(out.size());
  std::vector<int> to(size), sdisp(size), rdisp(size);
  for (int r = 0; r < size; ++r) {
    if (out[r].size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw RunError("DEM domain decomposition: more than 2 GB to send to one rank");
    to[r] = static_cast<int>(out[r].size());
  }
  from.assign(size, 0);
  MPI_Alltoall(to.data(), 1, MPI_INT, from.data(), 1, MPI_INT, comm);
  std::vector<char> send;
  for (int r = 0; r < size; ++r) {
    sdisp[r] = static_cast<int>(send.size());
    send.insert(send.end(), out[r].begin(), out[r].end());
  }
  int total = 0;
  for (int r = 0; r < size; ++r) {
    rdisp[r] = total;
    total += from[r];
  }
  std::vector<char> recv(static_cast<std::size_t>(total));
  MPI_Alltoallv(send.data(), to.data(), sdisp.data(), MPI_BYTE, recv.data(), from.data(),
                rdisp.data(), MPI_BYTE, comm);
  return recv;
}

/// Every particle of `whole`, in index order.
template <int D>
ParticleSweep<D> sweep_of(const dem::DemSystem<D>& whole) {
  return [&whole](const std::function<void(const Vec<D>&, double)>& f) {
    const auto& p = whole.particles();
    for (std::size_t i = 0; i < p.size(); ++i) f(p.x[i], p.r[i]);
  };
}

}  // namespace

template <int D>
DemDomain<D>::DemDomain(MPI_Comm comm, const dem::DemSystem<D>& whole,
                        const std::array<int, D>& dims, const dem::HealthLimits<D>* fixed) {
  make_grid(comm, whole, sweep_of(whole), dims, fixed);
}

template <int D>
DemDomain<D>::DemDomain(MPI_Comm comm, const dem::DemSystem<D>& like, const ParticleSweep<D>& whole,
                        const std::array<int, D>& dims, const dem::HealthLimits<D>* fixed) {
  make_grid(comm, like, whole, dims, fixed);
  if (balance_) balance_whole(whole);
}

template <int D>
void DemDomain<D>::make_grid(MPI_Comm comm, const dem::DemSystem<D>& like,
                             const ParticleSweep<D>& whole, const std::array<int, D>& dims,
                             const dem::HealthLimits<D>* fixed) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  grid_.periodic = like.settings().periodic;
  Vec<D> lo, hi, extent;
  for (int k = 0; k < D; ++k) {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -lo[k];
  }
  double rmax = 0.0, rmin = std::numeric_limits<double>::infinity();
  whole([&](const Vec<D>& x, double r) {
    for (int k = 0; k < D; ++k) {
      lo[k] = std::min(lo[k], x[k]);
      hi[k] = std::max(hi[k], x[k]);
    }
    rmax = std::max(rmax, r);
    rmin = std::min(rmin, r);
  });
  for (int k = 0; k < D; ++k)
    extent[k] =
        grid_.periodic.periodic[k] ? grid_.periodic.length(k) : std::max(hi[k] - lo[k], 2.0 * rmax);
  grid_.dims = dims[0] > 0 ? dims : BrickGrid<D>::choose_dims(size, extent);
  // The whole system's reach (`like` may hold none of its particles).
  const double reach = rmin <= rmax ? like.reach_factor_for(rmin) : like.reach_factor();
  halo_ = 2.0 * rmax * reach + like.settings().skin;
  std::array<int, D> periods{};
  for (int k = 0; k < D; ++k) periods[k] = grid_.periodic.periodic[k] ? 1 : 0;
  MPI_Cart_create(comm, D, grid_.dims.data(), periods.data(), 0, &cart_);
  MPI_Comm_rank(cart_, &rank_);
  MPI_Comm_size(cart_, &size_);
  std::array<int, D> c{};
  MPI_Cart_coords(cart_, rank_, D, c.data());
  if (c != grid_.coords_of(rank_)) throw RunError("MPI_Cart_create numbered the bricks otherwise");
  balance_ = fixed == nullptr;
  for (int k = 0; k < D; ++k) {
    grid_.cuts[k].assign(grid_.dims[k] - 1, 0.0);
    if (fixed == nullptr) continue;
    const double lo_k = grid_.periodic.periodic[k] ? grid_.periodic.lo[k] : fixed->domain_lo[k];
    const double hi_k = grid_.periodic.periodic[k] ? grid_.periodic.hi[k] : fixed->domain_hi[k];
    for (int c = 1; c < grid_.dims[k]; ++c)
      grid_.cuts[k][c - 1] = lo_k + (hi_k - lo_k) * c / grid_.dims[k];
  }
  send_index_.resize(size_);
  recv_count_.assign(size_, 0);
  send_buf_.resize(size_);
  recv_buf_.resize(size_);
}

template <int D>
DemDomain<D>::~DemDomain() {
  if (cart_ != MPI_COMM_NULL) MPI_Comm_free(&cart_);
}

/// The work of each owned particle, in units of one pair's contact kernel: half of each list
/// pair it takes part in (the pair's two particles share it) and one for its own integration,
/// wall queries and list build (LAMMPS' `balance weight neigh` idea). Without a list (at
/// set-up) every particle weighs one.
template <int D>
static std::vector<double> work_weights(const dem::DemSystem<D>& s) {
  const std::vector<std::uint32_t> pairs = s.owned_pair_counts();
  std::vector<double> w(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) w[i] = 1.0 + 0.5 * pairs[i];
  return w;
}

template <int D>
void DemDomain<D>::balance(const dem::DemSystem<D>& s, bool collective) {
  const auto& p = s.particles();
  const std::size_t no = s.owned();
  const std::vector<double> weight = work_weights(s);
  cut(
      [&](const std::function<void(const Vec<D>&, double)>& f) {
        for (std::size_t i = 0; i < no; ++i) f(p.x[i], weight[i]);
      },
      collective);
}

template <int D>
void DemDomain<D>::balance_whole(const ParticleSweep<D>& whole) {
  // No list yet: every particle weighs one, as work_weights has it without one.
  cut(
      [&](const std::function<void(const Vec<D>&, double)>& f) {
        whole([&](const Vec<D>& x, double) { f(x, 1.0); });
      },
      false);
}

template <int D>
void DemDomain<D>::cut(const ParticleSweep<D>& weighted, bool collective) {
  constexpr int kBins = 1024;
  for (int k = 0; k < D; ++k) {
    if (grid_.dims[k] == 1) continue;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    if (grid_.periodic.periodic[k]) {
      lo = grid_.periodic.lo[k];
      hi = grid_.periodic.hi[k];
    } else {
      weighted([&](const Vec<D>& x, double) {
        lo = std::min(lo, x[k]);
        hi = std::max(hi, x[k]);
      });
      if (collective) {
        MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_DOUBLE, MPI_MIN, cart_);
        MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_DOUBLE, MPI_MAX, cart_);
      }
      if (!(hi >= lo)) continue;            // no particles anywhere: keep the cuts
      hi += 1e-9 * std::max(1.0, hi - lo);  // the highest position inside the last bin
    }
    std::vector<double> counts(kBins, 0.0);
    const double scale = kBins / (hi - lo);
    weighted([&](const Vec<D>& x, double w) {
      const auto b = static_cast<long>((x[k] - lo) * scale);
      counts[std::clamp(b, 0L, static_cast<long>(kBins - 1))] += w;
    });
    if (collective) MPI_Allreduce(MPI_IN_PLACE, counts.data(), kBins, MPI_DOUBLE, MPI_SUM, cart_);
    grid_.cut_by_histogram(k, lo, hi, counts);
  }
  ++stats_.rebalances;
  builds_since_balance_ = 0;
}

template <int D>
void DemDomain<D>::migrate(dem::DemSystem<D>& s, bool whole) {
  const auto& p = s.particles();
  const std::size_t no = s.owned();
  const int nw = s.walls().count();
  dem::PairHistories<D> pairs = s.owned_pair_histories();
  const bool warm = s.shaped();
  std::vector<std::vector<char>> out(size_);
  std::vector<std::uint32_t> keep;
  keep.reserve(no);
  for (std::size_t i = 0; i < no; ++i) {
    Vec<D> x = p.x[i];
    grid_.periodic.wrap(x);
    const int to = grid_.owner(x);
    if (to == rank_)
      keep.push_back(static_cast<std::uint32_t>(i));
    else if (!whole)
      put_particle(out[to], s, pairs, i);
  }
  std::vector<char> in;
  if (!whole) {
    std::vector<int> from;
    in = exchange(cart_, out, from);
  }
  out.clear();
  out.shrink_to_fit();
  std::size_t arrivals = 0, arriving_pairs = 0;
  count_particles<D>(in.data(), in.data() + in.size(), nw, warm, arrivals, arriving_pairs);
  // The kept particles, in their order, in the system's own arrays (a copy would double the
  // set-up's peak), then the arrivals.
  dem::Particles<D> kept;
  std::vector<dem::ContactHistory<D>> kept_walls;
  s.release_particles(kept, kept_walls);
  keep_fields(kept, keep);
  reserve_more(kept, arrivals);
  for (std::size_t k = 0; k < keep.size(); ++k)
    for (int w = 0; w < nw; ++w) kept_walls[k * nw + w] = kept_walls[keep[k] * nw + w];
  kept_walls.resize(keep.size() * nw);
  kept_walls.reserve(kept_walls.size() + arrivals * nw);
  dem::PairHistories<D> kept_pairs;
  std::size_t kept_pair_count = 0;
  for (std::uint32_t i : keep) kept_pair_count += pairs.offsets[i + 1] - pairs.offsets[i];
  kept_pairs.offsets.reserve(keep.size() + arrivals + 1);
  kept_pairs.partner.reserve(kept_pair_count + arriving_pairs);
  kept_pairs.hist.reserve(kept_pair_count + arriving_pairs);
  if (warm) kept_pairs.warm.reserve(kept_pair_count + arriving_pairs);
  append_pairs(pairs, keep, kept_pairs);
  pairs = {};
  const char* at = in.data();
  const char* end = in.data() + in.size();
  while (at < end) take_particle(at, nw, warm, kept, kept_walls, kept_pairs);
  s.adopt_owned(std::move(kept), std::move(kept_walls), std::move(kept_pairs));
}

template <int D>
void DemDomain<D>::choose_ghosts(dem::DemSystem<D>& s) {
  const auto& p = s.particles();
  std::vector<std::vector<char>> out(size_);
  for (auto& v : send_index_) v.clear();
  for (std::size_t i = 0; i < p.size(); ++i)
    grid_.for_each_rank_near(p.x[i], halo_, [&](int r) {
      if (r == rank_) return;
      send_index_[r].push_back(static_cast<std::uint32_t>(i));
      put_fields(out[r], p, i);
    });
  std::vector<int> from;
  const std::vector<char> in = exchange(cart_, out, from);
  const std::size_t record = fields_bytes<D>();
  dem::Particles<D> g;
  const char* at = in.data();
  for (int r = 0; r < size_; ++r) {
    recv_count_[r] = static_cast<int>(from[r] / record);
    for (int k = 0; k < recv_count_[r]; ++k) take_fields(at, g);
  }
  s.adopt_ghosts(g);
}

template <int D>
void DemDomain<D>::update_stats(const dem::DemSystem<D>& s) {
  std::uint64_t owned = s.owned(), total = owned, fewest = owned;
  MPI_Allreduce(MPI_IN_PLACE, &fewest, 1, MPI_UINT64_T, MPI_MIN, cart_);
  stats_.fewest = fewest;
  MPI_Allreduce(MPI_IN_PLACE, &total, 1, MPI_UINT64_T, MPI_SUM, cart_);
  stats_.total = total;
  stats_.ghosts = s.particles().size() - owned;
  double work = 0.0;
  for (double w : work_weights(s)) work += w;
  double most = work, sum = work;
  MPI_Allreduce(MPI_IN_PLACE, &most, 1, MPI_DOUBLE, MPI_MAX, cart_);
  MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_DOUBLE, MPI_SUM, cart_);
  stats_.imbalance = sum > 0.0 ? most * size_ / sum : 1.0;
}

template <int D>
void DemDomain<D>::distribute(dem::DemSystem<D>& s) {
  if (balance_) balance(s, false);  // every rank holds every particle: the same cuts everywhere
  adopt_brick(s);
  s.shrink_memory();  // the whole system's arrays, now holding this rank's share
}

template <int D>
void DemDomain<D>::adopt_brick(dem::DemSystem<D>& s) {
  const double t0 = MPI_Wtime();
  migrate(s, true);
  choose_ghosts(s);
  update_stats(s);
  stats_.migration_seconds += MPI_Wtime() - t0;
}

template <int D>
void DemDomain<D>::cut_share(const dem::PositionSweep<D>& whole) {
  if (balance_)
    balance_whole([&](const std::function<void(const Vec<D>&, double)>& f) {
      whole([&](const Vec<D>& x) { f(x, 0.0); });
    });
}

template <int D>
void DemDomain<D>::adopt_share(dem::DemSystem<D>& s, dem::Particles<D>&& p,
                               std::vector<dem::ContactHistory<D>>&& wall_hist,
                               dem::PairHistories<D>&& pairs) {
  const double t0 = MPI_Wtime();
  s.adopt_owned(std::move(p), std::move(wall_hist), std::move(pairs));
  choose_ghosts(s);
  update_stats(s);
  stats_.migration_seconds += MPI_Wtime() - t0;
}

template <int D>
void DemDomain<D>::rebuild(dem::DemSystem<D>& s) {
  const double t0 = MPI_Wtime();
  // Even out the work when one rank has 10 % more than the mean, at most every tenth build
  // (a rebalance moves many particles).
  constexpr double kImbalance = 1.1;
  constexpr std::int64_t kBuildsBetween = 10;
  if (balance_ && ++builds_since_balance_ >= kBuildsBetween && stats_.imbalance > kImbalance)
    balance(s, true);
  migrate(s, false);
  choose_ghosts(s);
  update_stats(s);
  stats_.migration_seconds += MPI_Wtime() - t0;
}

template <int D>
bool DemDomain<D>::after_drift(dem::DemSystem<D>& s, bool rebuild_here) {
  const double t0 = MPI_Wtime();
  dem::Particles<D>& p = s.particles_mutable();
  requests_.clear();
  int slot = static_cast<int>(s.owned());
  std::vector<int> first(size_);
  for (int r = 0; r < size_; ++r) {
    first[r] = slot;
    slot += recv_count_[r];
    if (recv_count_[r] == 0) continue;
    recv_buf_[r].resize(static_cast<std::size_t>(recv_count_[r]) * kStateBytes<D>);
    requests_.emplace_back();
    MPI_Irecv(recv_buf_[r].data(), static_cast<int>(recv_buf_[r].size()), MPI_BYTE, r, 0, cart_,
              &requests_.back());
  }
  for (int r = 0; r < size_; ++r) {
    if (send_index_[r].empty()) continue;
    std::vector<char>& b = send_buf_[r];
    b.clear();
    for (std::uint32_t i : send_index_[r]) {
      put(b, p.x[i]);
      put(b, p.v[i]);
      put(b, p.w[i]);
      put(b, p.q[i]);
    }
    requests_.emplace_back();
    MPI_Isend(b.data(), static_cast<int>(b.size()), MPI_BYTE, r, 0, cart_, &requests_.back());
  }
  MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE);
  for (int r = 0; r < size_; ++r) {
    const char* at = recv_buf_[r].data();
    for (int k = 0; k < recv_count_[r]; ++k) {
      const int g = first[r] + k;
      p.x[g] = take<Vec<D>>(at);
      p.v[g] = take<Vec<D>>(at);
      p.w[g] = take<Rot<D>>(at);
      p.q[g] = take<dem::Orientation<D>>(at);
    }
  }
  int vote = rebuild_here ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &vote, 1, MPI_INT, MPI_LOR, cart_);
  stats_.exchange_seconds += MPI_Wtime() - t0;
  return vote != 0;
}

template class DemDomain<2>;
template class DemDomain<3>;

}  // namespace granflow::parallel
#endif  // GRANFLOW_HAS_MPI

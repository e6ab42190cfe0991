#pragma once
// Spatial domain decomposition of a DEM system over MPI ranks (docs/parallel.md), as LAMMPS
// and LIGGGHTS do it: each rank owns the particles in its brick (brick_grid.hpp) and holds,
// after them, ghost copies of the other ranks' particles within one cut-off (2 R_max + skin)
// of its brick. A pair across a brick face is computed on both ranks ("newton off": no
// reverse communication); the contact kernel is exactly antisymmetric and both ranks see the
// same bits of both particles, so the two copies of its history stay exact opposites.
//
// Each step the owners send their ghosts' positions, velocities, spins and orientations after
// the drift, and the ranks vote on a list build. At a list build the particles move to the
// rank that owns their position, carrying their wall histories and every pair history they
// take part in; the ghosts are chosen anew; every so often the cuts move to even out the
// work (particles and their pairs).
#include <mpi.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "granflow/dem/dem_simulation.hpp"
#include "granflow/dem/dem_system.hpp"
#include "granflow/parallel/brick_grid.hpp"

namespace granflow::parallel {

struct DomainStats {
  double exchange_seconds = 0.0;   // ghost refreshes and list-build votes, every step
  double migration_seconds = 0.0;  // migrations and ghost choices at list builds
  double imbalance = 1.0;          // most work on a rank / the mean, last build (work_weights)
  std::int64_t rebalances = 0;     // times the cuts moved
  std::uint64_t total = 0;         // particles on all ranks
  std::uint64_t fewest = 0;        // the fewest owned particles on a rank, last build
  std::uint64_t ghosts = 0;        // this rank's ghosts, last build
};

/// Visits each particle of a whole system once, with its position and radius, in any order:
/// run again for each pass of a set-up by bricks, so that no rank need hold the whole system.
template <int D>
using ParticleSweep = std::function<void(const std::function<void(const Vec<D>& x, double r)>&)>;

template <int D>
class DemDomain final : public dem::DomainLink<D> {
 public:
  /// The bricks for `whole` (the whole system, as every rank holds it at set-up) on the ranks
  /// of `comm`: the grid `dims`, or where it is all zero the one chosen from the particles'
  /// extent. With `fixed` (the case's domain box) the cuts are even over that box and never
  /// move; without, they follow the particles (balance).
  DemDomain(MPI_Comm comm, const dem::DemSystem<D>& whole, const std::array<int, D>& dims = {},
            const dem::HealthLimits<D>* fixed = nullptr);
  /// The same bricks for a whole system that no rank holds: `like` has its settings (no
  /// particles needed), `whole` visits its particles. The set-up's cuts (every particle weighs
  /// one) are made here, so that each rank can then build its brick's particles alone (owns)
  /// and hand them to adopt_brick.
  DemDomain(MPI_Comm comm, const dem::DemSystem<D>& like, const ParticleSweep<D>& whole,
            const std::array<int, D>& dims = {}, const dem::HealthLimits<D>* fixed = nullptr);
  ~DemDomain() override;
  DemDomain(const DemDomain&) = delete;
  DemDomain& operator=(const DemDomain&) = delete;

  /// Keeps on this rank the particles of its brick, of `s` which every rank holds whole (set-up,
  /// a checkpoint), with their histories, and builds the list with the ghosts.
  void distribute(dem::DemSystem<D>& s);
  /// Whether position x (wrapped on periodic axes) lies in this rank's brick.
  bool owns(Vec<D> x) const {
    grid_.periodic.wrap(x);
    return grid_.owner(x) == rank_;
  }
  /// `s` holds exactly the particles that this rank owns (owns), ids as in the whole system:
  /// chooses the ghosts and builds the list, as distribute does after its cuts.
  void adopt_brick(dem::DemSystem<D>& s);
  /// The cuts for a whole system's particles at the positions `whole` visits, where the cuts
  /// follow the particles (every particle weighs one, as at set-up): before a restart's ranks
  /// keep what they own.
  void cut_share(const dem::PositionSweep<D>& whole);
  /// The particles this rank keeps of a whole checkpoint (DemSystem::load_state_share), with
  /// their histories: adopts them, chooses the ghosts and builds the list.
  void adopt_share(dem::DemSystem<D>& s, dem::Particles<D>&& p,
                   std::vector<dem::ContactHistory<D>>&& wall_hist, dem::PairHistories<D>&& pairs);
  bool after_drift(dem::DemSystem<D>& s, bool rebuild_here) override;
  void rebuild(dem::DemSystem<D>& s) override;

  MPI_Comm comm() const { return cart_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  const BrickGrid<D>& grid() const { return grid_; }
  const DomainStats& stats() const { return stats_; }

 private:
  void make_grid(MPI_Comm comm, const dem::DemSystem<D>& like, const ParticleSweep<D>& whole,
                 const std::array<int, D>& dims, const dem::HealthLimits<D>* fixed);
  /// The set-up's cuts from every particle of `whole`, each weighing one.
  void balance_whole(const ParticleSweep<D>& whole);
  /// New cuts from the histograms of the owned positions, each weighted by its particle's work
  /// (`collective`: summed over the ranks; else every rank holds them all).
  void balance(const dem::DemSystem<D>& s, bool collective);
  /// The cuts from the histograms of the positions that `weighted` visits, each with its
  /// weight (in place of the radius).
  void cut(const ParticleSweep<D>& weighted, bool collective);
  /// Each owned particle to the rank owning its position (`whole`: every rank holds all of
  /// them; each keeps its own and sends nothing).
  void migrate(dem::DemSystem<D>& s, bool whole);
  void choose_ghosts(dem::DemSystem<D>& s);
  void update_stats(const dem::DemSystem<D>& s);

  MPI_Comm cart_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  BrickGrid<D> grid_;
  double halo_ = 0.0;  // 2 R_max × reach + skin: the list's longest cut-off
  // Ghosts: the owned particles sent to each rank (indices), and how many came from each.
  std::vector<std::vector<std::uint32_t>> send_index_;
  std::vector<int> recv_count_;
  std::vector<std::vector<char>> send_buf_, recv_buf_;
  std::vector<MPI_Request> requests_;
  std::int64_t builds_since_balance_ = 0;
  bool balance_ = true;
  DomainStats stats_;
};

extern template class DemDomain<2>;
extern template class DemDomain<3>;

}  // namespace granflow::parallel

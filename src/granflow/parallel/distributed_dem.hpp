#pragma once
// A DEM simulation over the ranks of an MPI run, behind the run driver's Simulation interface:
// each rank steps its brick (dem_domain.hpp); frames are gathered, sorted by id, on rank 0
// alone (which writes them and computes the measures: no other rank holds the whole frame),
// diagnostics and the health check are reduced over the ranks, and a checkpoint is the whole system
// written on rank 0 in the plain format, a window of ids at a time (whole_state.hpp), which any
// number of ranks (or a plain run) restarts from.
#include <mpi.h>

#include <memory>

#include "granflow/dem/dem_simulation.hpp"
#include "granflow/parallel/dem_domain.hpp"
#include "granflow/parallel/id_order.hpp"
#include "granflow/parallel/lockstep_file.hpp"
#include "granflow/parallel/mpi_reduction.hpp"

namespace granflow::parallel {

template <int D>
class DistributedDemSimulation final : public Simulation {
 public:
  /// `dims`: the brick grid (all zero: chosen from the extent); `balance`: see DemDomain.
  /// `inner` holds the whole system; each rank keeps its brick's share.
  DistributedDemSimulation(std::unique_ptr<dem::DemSimulation<D>> inner, MPI_Comm comm,
                           const std::array<int, D>& dims, bool balance);
  /// `inner` holds no particle, `whole` the system on disk: the cuts are made from its
  /// positions, then each rank reads its brick's particles alone (set-up by bricks).
  DistributedDemSimulation(std::unique_ptr<dem::DemSimulation<D>> inner, MPI_Comm comm,
                           const std::array<int, D>& dims, bool balance,
                           dem::StateOnDisk<D>&& whole);
  ~DistributedDemSimulation() override;

  std::string method() const override { return inner_->method(); }
  int dimension() const override { return D; }
  std::size_t particle_count() const override { return domain_->stats().total; }
  double time() const override { return inner_->time(); }
  std::int64_t step_index() const override { return inner_->step_index(); }
  double time_step() const override { return inner_->time_step(); }
  void step() override { inner_->step(); }

  ParticleFrame particles() const override;
  bool frame_here() const override { return domain_->rank() == 0; }
  /// This rank's owned particles, in its own order.
  std::optional<ParticleFrame> piece() const override { return inner_->particles(); }
  bool streams_frame() const override { return true; }
  /// The frame as particles() gathers it, its arrays sent to rank 0 a window of ids at a time
  /// (IdOrder) and written as they come: no rank holds the whole frame.
  void write_streamed_frame(std::ostream& out, const ParticleFrame& piece) const override;
  const RankReduction& ranks() const override { return ranks_; }
  const SharedFileReading* shared_reading() const override { return &reading_; }
  WallFrame walls() const override { return inner_->walls(); }
  std::vector<Quantity> derived_quantities() const override;
  std::vector<Quantity> diagnostics() const override;
  std::optional<std::string> health_problem() const override;
  void save_state(BinaryWriter& out) const override;
  void load_state(BinaryReader& in) override;

  const DemDomain<D>& domain() const { return *domain_; }
  dem::DemSystem<D>& system() { return inner_->system(); }

 private:
  std::unique_ptr<dem::DemSimulation<D>> inner_;
  std::unique_ptr<DemDomain<D>> domain_;
  std::uint64_t setup_particles_ = 0;       // the particles this rank held whole at set-up
  MpiReduction ranks_{MPI_COMM_NULL};       // over domain_'s communicator, once it is made
  LockstepReading reading_{MPI_COMM_NULL};  // the same
};

extern template class DistributedDemSimulation<2>;
extern template class DistributedDemSimulation<3>;

}  // namespace granflow::parallel

#pragma once
// An SPH simulation over the ranks of an MPI run (docs/parallel.md SPH), behind the run
// driver's Simulation interface: every rank holds the whole state and steps it in lockstep; the
// solver computes the pair sums and particle updates of this rank's run of chunks and shares
// them with MPI_Allgatherv (sph::RankExchange), so that every rank ends each step with the
// state of a plain run, bit for bit. Frames, measures, health and checkpoints are then the
// plain run's on every rank, with no gather.
#include <mpi.h>

#include <memory>

#include "granflow/core/simulation.hpp"
#include "granflow/parallel/lockstep_file.hpp"
#include "granflow/sph/sph_solver.hpp"

namespace granflow::parallel {

/// sph::RankExchange over an MPI communicator, timing the exchanges.
class MpiRankExchange final : public sph::RankExchange {
 public:
  explicit MpiRankExchange(MPI_Comm comm);
  int rank() const override { return rank_; }
  int ranks() const override { return size_; }
  void share(std::vector<double>& buffer, const std::vector<std::int64_t>& offsets) override;

  MPI_Comm comm() const { return comm_; }
  double seconds() const { return seconds_; }  // in share, this rank
  double bytes_received() const { return bytes_; }

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::vector<int> counts_, displs_;
  double seconds_ = 0.0, bytes_ = 0.0;
};

class DistributedSphSimulation final : public Simulation {
 public:
  /// `inner`: an SPH simulation of make_sph_simulation, set up alike on every rank.
  DistributedSphSimulation(std::unique_ptr<Simulation> inner, MPI_Comm comm);
  ~DistributedSphSimulation() override;

  std::string method() const override { return inner_->method(); }
  int dimension() const override { return inner_->dimension(); }
  std::size_t particle_count() const override { return inner_->particle_count(); }
  double time() const override { return inner_->time(); }
  std::int64_t step_index() const override { return inner_->step_index(); }
  double time_step() const override { return inner_->time_step(); }
  void step() override;

  ParticleFrame particles() const override { return inner_->particles(); }
  WallFrame walls() const override { return inner_->walls(); }
  std::vector<Quantity> derived_quantities() const override;
  std::vector<Quantity> diagnostics() const override;
  // The state is the same on every rank: so is the verdict.
  std::optional<std::string> health_problem() const override { return inner_->health_problem(); }
  void save_state(BinaryWriter& out) const override { inner_->save_state(out); }
  void load_state(BinaryReader& in) override { inner_->load_state(in); }
  const SharedFileReading* shared_reading() const override { return &reading_; }

 private:
  MpiRankExchange exchange_;
  LockstepReading reading_{exchange_.comm()};
  std::unique_ptr<Simulation> inner_;
  sph::SphSolver& solver_;
  std::int64_t steps_ = 0;  // taken by this process
};

}  // namespace granflow::parallel

// Compiled with MPI only (GRANFLOW_HAS_MPI): distribute_simulation builds it.
#if GRANFLOW_HAS_MPI
#include "granflow/parallel/distributed_sph.hpp"

#include <fmt/format.h>

#include <chrono>
#include <limits>

#include "granflow/cases/sph_case.hpp"
#include "granflow/core/error.hpp"

namespace granflow::parallel {

MpiRankExchange::MpiRankExchange(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  counts_.resize(size_);
  displs_.resize(size_);
}

void MpiRankExchange::share(std::vector<double>& buffer, const std::vector<std::int64_t>& offsets) {
  if (offsets.back() == 0) return;  // nothing anywhere: every rank sees the same offsets
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < size_; ++r) {
    displs_[r] = static_cast<int>(offsets[r]);
    counts_[r] = static_cast<int>(offsets[r + 1] - offsets[r]);
  }
  MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, buffer.data(), counts_.data(), displs_.data(),
                 MPI_DOUBLE, comm_);
  bytes_ += 8.0 * static_cast<double>(offsets.back() - counts_[rank_]);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

DistributedSphSimulation::DistributedSphSimulation(std::unique_ptr<Simulation> inner, MPI_Comm comm)
    : exchange_(comm), inner_(std::move(inner)), solver_(sph_solver_of(*inner_)) {
  // MPI counts are int: an exchange holds at most 25 values per particle (the updated rows).
  constexpr std::size_t kMostValuesPerParticle = 32;
  if (solver_.size() >
      static_cast<std::size_t>(std::numeric_limits<int>::max()) / kMostValuesPerParticle)
    throw InputError(fmt::format(
        "SPH on {} ranks: {} particles exceed what one MPI exchange counts ({} at most); run "
        "it on one rank",
        exchange_.ranks(), solver_.size(),
        std::numeric_limits<int>::max() / kMostValuesPerParticle));
  solver_.share_over_ranks(&exchange_);
}

DistributedSphSimulation::~DistributedSphSimulation() {
  solver_.share_over_ranks(nullptr);
}

void DistributedSphSimulation::step() {
  inner_->step();
  ++steps_;
}

std::vector<Quantity> DistributedSphSimulation::derived_quantities() const {
  std::vector<Quantity> q = inner_->derived_quantities();
  q.push_back({"mpi_ranks", static_cast<double>(exchange_.ranks()), "-",
               "chunks of rows shared over the ranks, the state on every rank"});
  return q;
}

std::vector<Quantity> DistributedSphSimulation::diagnostics() const {
  const MPI_Comm comm = exchange_.comm();
  std::vector<Quantity> d = inner_->diagnostics();
  const auto [lo, hi] = solver_.own_rows();
  const double rows = static_cast<double>(hi - lo);
  double most = rows, fewest = rows;
  MPI_Allreduce(MPI_IN_PLACE, &most, 1, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(MPI_IN_PLACE, &fewest, 1, MPI_DOUBLE, MPI_MIN, comm);
  const double mean = static_cast<double>(solver_.size()) / exchange_.ranks();
  double slowest[2] = {exchange_.seconds(),
                       steps_ > 0 ? exchange_.bytes_received() / static_cast<double>(steps_) : 0.0};
  MPI_Allreduce(MPI_IN_PLACE, slowest, 2, MPI_DOUBLE, MPI_MAX, comm);
  d.push_back({"mpi_ranks", static_cast<double>(exchange_.ranks()), "-", ""});
  d.push_back({"mpi_imbalance", mean > 0.0 ? most / mean : 1.0, "-",
               "most rows (particles) a rank updates / the mean, at the last list build"});
  d.push_back({"mpi_fewest_particles", fewest, "-",
               "the fewest rows (particles) a rank updates, at the last list build"});
  d.push_back({"mpi_exchange_bytes_per_step", slowest[1], "B",
               "received per step by a rank (the most): halos, updated rows, accelerations"});
  d.push_back({"mpi_exchange_seconds", slowest[0], "s",
               "MPI_Allgatherv of halos and rows, waits for the other ranks included (the "
               "slowest rank)"});
  return d;
}

}  // namespace granflow::parallel
#endif  // GRANFLOW_HAS_MPI

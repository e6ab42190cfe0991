#pragma once
// A new DEM packing made by bricks over the ranks of an MPI run (docs/parallel.md Set-up by
// bricks): the packing's grains are stepped as a distributed run steps them (dem_domain.hpp),
// its decisions reduced over the ranks (dem::PackingRanks), and the packed bed written to the
// packing cache by rank 0 as a whole system (whole_state.hpp).
#include <mpi.h>

#include <memory>

#include "granflow/dem/packing.hpp"
#include "granflow/parallel/dem_domain.hpp"

namespace granflow::parallel {

template <int D>
class PackingBricks final : public dem::PackingRanks<D> {
 public:
  /// Over the ranks of `comm` (collective from cut on).
  explicit PackingBricks(MPI_Comm comm) : comm_(comm) {}
  ~PackingBricks() override;
  PackingBricks(const PackingBricks&) = delete;
  PackingBricks& operator=(const PackingBricks&) = delete;

  void cut(const dem::DemSystem<D>& like, const std::vector<Vec<D>>& x,
           const std::vector<double>& r) override;
  bool owns(const Vec<D>& x) const override { return domain_->owns(x); }
  void adopt(dem::DemSystem<D>& s) override;
  /// Rank 0's sum, sent to all (an all-reduce need not give every rank the same bits).
  double sum(double v) const override;
  double max(double v) const override;
  int size() const override;

  void write_state(BinaryWriter& out, const dem::DemSystem<D>& s) const override;
  const DemDomain<D>& domain() const { return *domain_; }

 private:
  MPI_Comm comm() const { return domain_ ? domain_->comm() : comm_; }
  MPI_Comm comm_;
  std::unique_ptr<DemDomain<D>> domain_;
  dem::DemSystem<D>* linked_ = nullptr;  // the system stepped through domain_
};

extern template class PackingBricks<2>;
extern template class PackingBricks<3>;

}  // namespace granflow::parallel

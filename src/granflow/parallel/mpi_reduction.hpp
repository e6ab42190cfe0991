#pragma once
// The measures' reductions over the ranks of an MPI run (core/rank_reduction.hpp): element by
// element, in place, the result on every rank.
#include <mpi.h>

#include <climits>
#include <span>

#include "granflow/core/error.hpp"
#include "granflow/core/rank_reduction.hpp"

namespace granflow::parallel {

class MpiReduction final : public RankReduction {
 public:
  explicit MpiReduction(MPI_Comm comm) : comm_(comm) {}
  using RankReduction::max;
  using RankReduction::sum;
  void sum(std::span<double> values) const override { reduce(values, MPI_SUM); }
  void max(std::span<double> values) const override { reduce(values, MPI_MAX); }

 private:
  void reduce(std::span<double> values, MPI_Op op) const {
    if (values.size() > static_cast<std::size_t>(INT_MAX))
      throw RunError("a measure's reduction over the ranks exceeds MPI's count limit");
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, op,
                  comm_);
  }
  MPI_Comm comm_;
};

}  // namespace granflow::parallel

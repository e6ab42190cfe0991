#pragma once
// The measures' reductions over the ranks of an MPI run (core/rank_reduction.hpp): element by
// element, in place, the result on every rank.
#include <mpi.h>

#include <climits>
#include <span>
#include <vector>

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
  Gathered gather(std::span<const double> values) const override {
    int size = 1, rank = 0;
    MPI_Comm_size(comm_, &size);
    MPI_Comm_rank(comm_, &rank);
    const int n = count_of(values.size());
    std::vector<int> counts(static_cast<std::size_t>(size)), first(static_cast<std::size_t>(size));
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
    long long total = 0;
    for (int r = 0; r < size; ++r) {
      first[static_cast<std::size_t>(r)] = static_cast<int>(total);
      total += counts[static_cast<std::size_t>(r)];
    }
    if (total > INT_MAX) throw RunError("a measure's gather over the ranks exceeds MPI's limit");
    Gathered g;
    g.values.resize(static_cast<std::size_t>(total));
    g.own_first = static_cast<std::size_t>(first[static_cast<std::size_t>(rank)]);
    MPI_Allgatherv(values.data(), n, MPI_DOUBLE, g.values.data(), counts.data(), first.data(),
                   MPI_DOUBLE, comm_);
    return g;
  }

 private:
  /// MPI's int count of n values.
  static int count_of(std::size_t n) {
    if (n > static_cast<std::size_t>(INT_MAX))
      throw RunError("a measure's reduction over the ranks exceeds MPI's count limit");
    return static_cast<int>(n);
  }
  void reduce(std::span<double> values, MPI_Op op) const {
    MPI_Allreduce(MPI_IN_PLACE, values.data(), count_of(values.size()), MPI_DOUBLE, op, comm_);
  }
  MPI_Comm comm_;
};

}  // namespace granflow::parallel

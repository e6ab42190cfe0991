#pragma once
// The domain decomposition's bricks: a Cartesian grid of dims[0] × … × dims[D−1] ranks, each
// axis cut at increasing positions (docs/parallel.md). The outer bricks reach to infinity (to
// the box's faces on a periodic axis), so every position has an owner. The cuts move to even
// out the particle counts along each axis (LAMMPS' "balance shift" idea: one axis at a time,
// from the histogram of the positions).
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "granflow/core/vec.hpp"
#include "granflow/neighbor/periodic_box.hpp"

namespace granflow::parallel {

template <int D>
struct BrickGrid {
  std::array<int, D> dims{};
  std::array<std::vector<double>, D> cuts;  // dims[k] − 1 interior cuts on axis k, increasing
  PeriodicBox<D> periodic;

  /// The grid of `ranks` bricks whose faces have the least area (the halo exchanged) for
  /// particles spread over `extent`. Ties go to cutting the first axis more.
  static std::array<int, D> choose_dims(int ranks, const Vec<D>& extent);

  int rank_count() const {
    int n = 1;
    for (int k = 0; k < D; ++k) n *= dims[k];
    return n;
  }
  /// Row-major rank of brick coordinates (the order of MPI_Cart_create without reordering).
  int rank_of(const std::array<int, D>& c) const {
    int r = 0;
    for (int k = 0; k < D; ++k) r = r * dims[k] + c[k];
    return r;
  }
  std::array<int, D> coords_of(int rank) const {
    std::array<int, D> c{};
    for (int k = D - 1; k >= 0; --k) {
      c[k] = rank % dims[k];
      rank /= dims[k];
    }
    return c;
  }
  /// The brick coordinate along axis k of position x_k.
  int coordinate(int k, double x) const {
    return static_cast<int>(std::upper_bound(cuts[k].begin(), cuts[k].end(), x) - cuts[k].begin());
  }
  int owner(const Vec<D>& x) const {
    std::array<int, D> c{};
    for (int k = 0; k < D; ++k) c[k] = coordinate(k, x[k]);
    return rank_of(c);
  }
  /// Brick c's interval on axis k (to the box's faces on a periodic axis).
  double lower(int k, int c) const {
    if (c > 0) return cuts[k][c - 1];
    return periodic.periodic[k] ? periodic.lo[k] : -std::numeric_limits<double>::infinity();
  }
  double upper(int k, int c) const {
    if (c < dims[k] - 1) return cuts[k][c];
    return periodic.periodic[k] ? periodic.hi[k] : std::numeric_limits<double>::infinity();
  }
  /// Calls f(rank) once for each rank whose brick, grown by `halo` on every side, holds x or,
  /// across a periodic axis, an image of x.
  template <class F>
  void for_each_rank_near(const Vec<D>& x, double halo, F&& f) const {
    std::array<std::vector<int>, D> near;  // per axis: the brick coordinates that qualify
    for (int k = 0; k < D; ++k) {
      const double l = periodic.periodic[k] && dims[k] > 1 ? periodic.length(k) : 0.0;
      for (int c = 0; c < dims[k]; ++c) {
        const double lo = lower(k, c) - halo, hi = upper(k, c) + halo;
        auto holds = [&](double y) { return y >= lo && y <= hi; };
        if (holds(x[k]) || (l > 0.0 && (holds(x[k] - l) || holds(x[k] + l)))) near[k].push_back(c);
      }
      if (near[k].empty()) return;
    }
    std::array<std::size_t, D> at{};
    for (;;) {
      std::array<int, D> c{};
      for (int k = 0; k < D; ++k) c[k] = near[k][at[k]];
      f(rank_of(c));
      int k = D - 1;
      while (k >= 0 && ++at[k] == near[k].size()) at[k--] = 0;
      if (k < 0) return;
    }
  }
  /// Cuts along axis k so that each slab holds about the same share of `counts`, a histogram
  /// of the positions over [lo, hi) in equal bins (linear within a bin).
  void cut_by_histogram(int k, double lo, double hi, const std::vector<double>& counts);
};

extern template struct BrickGrid<2>;
extern template struct BrickGrid<3>;

}  // namespace granflow::parallel

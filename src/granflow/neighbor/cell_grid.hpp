#pragma once
// A uniform cell grid over the bounding box of a point set, built by counting sort into CSR
// layout (cell_start_, items_). Queries visit the 3^D cells around a position. Shared by DEM
// (to build Verlet lists) and SPH (to build the per-step neighbour list). Optionally periodic
// along some axes (PeriodicBox): there the grid spans the box exactly with a whole number of
// cells and the neighbouring cells wrap around (each distinct cell visited once).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "granflow/core/vec.hpp"
#include "granflow/neighbor/periodic_box.hpp"

namespace granflow {

template <int D>
class CellGrid {
 public:
  /// Bins `x` into cells of edge >= `cell_size`. The cell edge grows if the box would need
  /// more than ~4 cells per point (scattered particles must not exhaust memory).
  void build(const std::vector<Vec<D>>& x, double cell_size) {
    build(x, cell_size, PeriodicBox<D>{});
  }
  /// As above; on the periodic axes of `box` the points must lie in [lo, hi) and the grid
  /// covers exactly that interval.
  void build(const std::vector<Vec<D>>& x, double cell_size, const PeriodicBox<D>& box) {
    const std::size_t n = x.size();
    periodic_ = box.periodic;
    periodic_any_ = box.any();
    Vec<D> lo, hi;
    for (int k = 0; k < D; ++k) {
      lo[k] = std::numeric_limits<double>::max();
      hi[k] = std::numeric_limits<double>::lowest();
    }
    for (const auto& p : x)
      for (int k = 0; k < D; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
    if (n == 0) lo = hi = Vec<D>{};
    for (int k = 0; k < D; ++k)
      if (periodic_[k]) {
        lo[k] = box.lo[k];
        hi[k] = box.hi[k];
      }
    // Periodic axis: a whole number of cells of edge >= `edge` over the box length.
    auto periodic_cells = [&](int k, double edge) {
      return std::max(1.0, std::floor((hi[k] - lo[k]) / edge));
    };
    double edge = cell_size;
    const double max_cells = 4.0 * static_cast<double>(std::max<std::size_t>(n, 1)) + 64.0;
    for (;;) {
      double cells = 1.0;
      for (int k = 0; k < D; ++k)
        cells *= periodic_[k] ? periodic_cells(k, edge) : std::floor((hi[k] - lo[k]) / edge) + 1.0;
      if (cells <= max_cells) break;
      edge *= 1.5;
    }
    lo_ = lo;
    edge_ = edge;
    std::size_t total = 1;
    for (int k = 0; k < D; ++k) {
      if (periodic_[k]) {
        dims_[k] = static_cast<int>(periodic_cells(k, edge));
        inv_edge_[k] = dims_[k] / (hi[k] - lo[k]);
      } else {
        inv_edge_[k] = 1.0 / edge;
        dims_[k] = static_cast<int>(std::floor((hi[k] - lo[k]) * inv_edge_[k])) + 1;
      }
      total *= static_cast<std::size_t>(dims_[k]);
    }
    cell_of_.resize(n);
    cell_start_.assign(total + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      cell_of_[i] = linear(coords(x[i]));
      ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < total; ++c) cell_start_[c + 1] += cell_start_[c];
    items_.resize(n);
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);  // member: no allocation per build
    for (std::size_t i = 0; i < n; ++i)
      items_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  /// Calls f(j) for every point j in the cells around `p` (a superset of those within the
  /// cell edge of p, in cell order).
  template <class F>
  void for_each_near(const Vec<D>& p, F&& f) const {
    const auto c = coords(p);
    if (periodic_any_) {
      for_each_near_periodic(c, f);
      return;
    }
    std::array<int, D> from, to;
    for (int k = 0; k < D; ++k) {
      from[k] = std::max(c[k] - 1, 0);
      to[k] = std::min(c[k] + 1, dims_[k] - 1);
    }
    if constexpr (D == 2) {
      for (int cy = from[1]; cy <= to[1]; ++cy) {
        const std::size_t row = static_cast<std::size_t>(cy) * dims_[0];
        visit_range(row + from[0], row + to[0], f);
      }
    } else {
      for (int cz = from[2]; cz <= to[2]; ++cz)
        for (int cy = from[1]; cy <= to[1]; ++cy) {
          const std::size_t row = (static_cast<std::size_t>(cz) * dims_[1] + cy) * dims_[0];
          visit_range(row + from[0], row + to[0], f);
        }
    }
  }

  /// Point indices in cell order: a locality-preserving permutation for reordering.
  const std::vector<std::uint32_t>& points_in_cell_order() const { return items_; }
  /// Point indices in cell order with the axes reordered: the axis of fewest cells fastest, that
  /// of most cells slowest (ties by axis). Neighbours then lie within about one layer of cells
  /// across the longest axis in this order, fewer points than a layer across another axis.
  void points_in_layer_order(std::vector<std::uint32_t>& order) const {
    std::array<int, D> axis;  // fastest first
    for (int k = 0; k < D; ++k) axis[k] = k;
    std::stable_sort(axis.begin(), axis.end(), [&](int a, int b) { return dims_[a] < dims_[b]; });
    auto layered = [&](std::size_t cell) {
      std::array<std::size_t, D> c;
      for (int k = 0; k < D; ++k) {
        c[k] = cell % static_cast<std::size_t>(dims_[k]);
        cell /= static_cast<std::size_t>(dims_[k]);
      }
      std::size_t idx = c[axis[D - 1]];
      for (int k = D - 2; k >= 0; --k) idx = idx * dims_[axis[k]] + c[axis[k]];
      return idx;
    };
    const std::size_t n = cell_of_.size(), total = cell_count();
    std::vector<std::uint32_t> start(total + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[layered(cell_of_[i]) + 1];
    for (std::size_t c = 0; c < total; ++c) start[c + 1] += start[c];
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      order[start[layered(cell_of_[i])]++] = static_cast<std::uint32_t>(i);
  }
  double cell_edge() const { return edge_; }
  std::size_t cell_count() const { return cell_start_.empty() ? 0 : cell_start_.size() - 1; }

 private:
  /// The distinct cells next to c along axis k (wrapping on a periodic axis); returns how many.
  int near_cells(int k, int c, std::array<int, 3>& out) const {
    const int n = dims_[k];
    if (!periodic_[k]) {
      int m = 0;
      for (int a = std::max(c - 1, 0); a <= std::min(c + 1, n - 1); ++a) out[m++] = a;
      return m;
    }
    if (n >= 3) {
      out = {c == 0 ? n - 1 : c - 1, c, c + 1 == n ? 0 : c + 1};
      return 3;
    }
    for (int a = 0; a < n; ++a) out[a] = a;
    return n;
  }
  template <class F>
  void for_each_near_periodic(const std::array<int, D>& c, F& f) const {
    std::array<std::array<int, 3>, D> cells;
    std::array<int, D> m;
    for (int k = 0; k < D; ++k) m[k] = near_cells(k, c[k], cells[k]);
    if constexpr (D == 2) {
      for (int a = 0; a < m[1]; ++a) {
        const std::size_t row = static_cast<std::size_t>(cells[1][a]) * dims_[0];
        for (int b = 0; b < m[0]; ++b) visit_range(row + cells[0][b], row + cells[0][b], f);
      }
    } else {
      for (int a2 = 0; a2 < m[2]; ++a2)
        for (int a = 0; a < m[1]; ++a) {
          const std::size_t row =
              (static_cast<std::size_t>(cells[2][a2]) * dims_[1] + cells[1][a]) * dims_[0];
          for (int b = 0; b < m[0]; ++b) visit_range(row + cells[0][b], row + cells[0][b], f);
        }
    }
  }
  std::array<int, D> coords(const Vec<D>& p) const {
    std::array<int, D> c;
    for (int k = 0; k < D; ++k) {
      const int v = static_cast<int>(std::floor((p[k] - lo_[k]) * inv_edge_[k]));
      c[k] = std::clamp(v, 0, dims_[k] - 1);
    }
    return c;
  }
  std::size_t linear(const std::array<int, D>& c) const {
    std::size_t idx = static_cast<std::size_t>(c[D - 1]);
    for (int k = D - 2; k >= 0; --k) idx = idx * dims_[k] + c[k];
    return idx;
  }
  template <class F>
  void visit_range(std::size_t c0, std::size_t c1, F& f) const {
    for (std::uint32_t a = cell_start_[c0]; a < cell_start_[c1 + 1]; ++a) f(items_[a]);
  }

  Vec<D> lo_{};
  double edge_ = 1.0;
  std::array<double, D> inv_edge_{};  // per axis: a periodic axis fits its box exactly
  std::array<int, D> dims_{};
  std::array<bool, D> periodic_{};
  bool periodic_any_ = false;
  std::vector<std::uint32_t> cell_start_;  // CSR offsets, size cells + 1
  std::vector<std::uint32_t> items_;       // point indices grouped by cell
  std::vector<std::size_t> cell_of_;
  std::vector<std::uint32_t> fill_;  // counting-sort cursors, reused between builds
};

}  // namespace granflow

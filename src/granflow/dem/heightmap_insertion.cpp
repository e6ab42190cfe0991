#include "granflow/dem/heightmap_insertion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace granflow::dem {

namespace {

// Random positions tried per grain: the lowest wins, which fills the surface's hollows first
// and keeps it level; from there the grain moves down the surface (a pattern search with steps
// of R/2 to R/16) to where it rests in a pocket on the grains below, as if it had rolled.
constexpr int kCandidates = 4;
constexpr int kStepHalvings = 4;
constexpr int kMovesPerStep = 8;

}  // namespace

template <int D>
std::vector<Vec<D>> heightmap_positions(const std::vector<double>& radii, const PackingRegion& g,
                                        double gap, SplitMix64& rng) {
  // The map holds, at the centre of each cell of the (x, z) plane, the top of the grains
  // placed so far, each enlarged by gap / 2. A grain enlarged by gap/2 contains every point
  // within gap/2 of the grain, so where the enlarged grains are apart at the cell centres,
  // and every point of the plane lies within gap/2 of a centre (cells of side gap/2), the
  // grains themselves are apart everywhere.
  const double grow = 0.5 * gap;
  const double h = D == 3 ? grow * std::sqrt(2.0) : 2.0 * grow;  // every point within gap/2
  const double width = g.x_hi - g.x_lo, depth = D == 3 ? g.z_hi - g.z_lo : h;
  const auto nx = static_cast<std::ptrdiff_t>(std::ceil(width / h));
  const auto nz = D == 3 ? static_cast<std::ptrdiff_t>(std::ceil(depth / h)) : 1;
  std::vector<double> top(static_cast<std::size_t>(nx * nz),
                          -std::numeric_limits<double>::infinity());
  std::vector<Vec<D>> out(radii.size());

  // Visits the cells within `reach` of (x, z): f(cell index, squared distance).
  auto cells = [&](double x, double z, double reach, auto&& f) {
    const auto i0 = std::max<std::ptrdiff_t>(
        0, static_cast<std::ptrdiff_t>(std::floor((x - reach - g.x_lo) / h)));
    const auto i1 = std::min<std::ptrdiff_t>(
        nx - 1, static_cast<std::ptrdiff_t>(std::floor((x + reach - g.x_lo) / h)));
    std::ptrdiff_t k0 = 0, k1 = 0;
    if constexpr (D == 3) {
      k0 = std::max<std::ptrdiff_t>(
          0, static_cast<std::ptrdiff_t>(std::floor((z - reach - g.z_lo) / h)));
      k1 = std::min<std::ptrdiff_t>(
          nz - 1, static_cast<std::ptrdiff_t>(std::floor((z + reach - g.z_lo) / h)));
    }
    const double r2 = reach * reach;
    for (std::ptrdiff_t i = i0; i <= i1; ++i) {
      const double dx = g.x_lo + (static_cast<double>(i) + 0.5) * h - x;
      for (std::ptrdiff_t k = k0; k <= k1; ++k) {
        const double dz = D == 3 ? g.z_lo + (static_cast<double>(k) + 0.5) * h - z : 0.0;
        const double d2 = dx * dx + dz * dz;
        if (d2 <= r2) f(static_cast<std::size_t>(i * nz + k), d2);
      }
    }
  };

  for (std::size_t n = 0; n < radii.size(); ++n) {
    const double r = radii[n], reach = r + grow;
    const double x_lo = g.x_lo + r + gap, x_hi = g.x_hi - r - gap;
    const double z_lo = g.z_lo + r + gap, z_hi = g.z_hi - r - gap;
    if (x_hi < x_lo || (D == 3 && z_hi < z_lo))
      throw std::runtime_error("a grain is wider than the container");
    // The lowest height at which the grain centred over (x, z) clears the floor and the map.
    auto rest_height = [&](double x, double z) {
      double y = g.y_floor + r + gap;
      cells(x, z, reach, [&](std::size_t cell, double d2) {
        y = std::max(y, top[cell] + std::sqrt(reach * reach - d2));
      });
      return y;
    };
    double best = std::numeric_limits<double>::infinity(), best_x = 0.0, best_z = 0.0;
    for (int c = 0; c < kCandidates; ++c) {
      const double x = x_lo + (x_hi - x_lo) * rng.uniform();
      const double z = D == 3 ? z_lo + (z_hi - z_lo) * rng.uniform() : 0.0;
      const double y = rest_height(x, z);
      if (y < best) {
        best = y;
        best_x = x;
        best_z = z;
      }
    }
    double step = 0.5 * r;
    for (int halving = 0; halving < kStepHalvings; ++halving, step *= 0.5) {
      for (int move = 0; move < kMovesPerStep; ++move) {
        const double dx[4] = {step, -step, 0.0, 0.0}, dz[4] = {0.0, 0.0, step, -step};
        double y_new = best, x_new = best_x, z_new = best_z;
        for (int k = 0; k < (D == 3 ? 4 : 2); ++k) {
          const double x = std::clamp(best_x + dx[k], x_lo, x_hi);
          const double z = D == 3 ? std::clamp(best_z + dz[k], z_lo, z_hi) : 0.0;
          const double y = rest_height(x, z);
          if (y < y_new) {
            y_new = y;
            x_new = x;
            z_new = z;
          }
        }
        if (y_new >= best) break;
        best = y_new;
        best_x = x_new;
        best_z = z_new;
      }
    }
    cells(best_x, best_z, reach, [&](std::size_t cell, double d2) {
      top[cell] = std::max(top[cell], best + std::sqrt(reach * reach - d2));
    });
    Vec<D> p{};
    p[0] = best_x;
    p[1] = best;
    if constexpr (D == 3) p[2] = best_z;
    out[n] = p;
  }
  return out;
}

template std::vector<Vec<2>> heightmap_positions<2>(const std::vector<double>&,
                                                    const PackingRegion&, double, SplitMix64&);
template std::vector<Vec<3>> heightmap_positions<3>(const std::vector<double>&,
                                                    const PackingRegion&, double, SplitMix64&);

}  // namespace granflow::dem

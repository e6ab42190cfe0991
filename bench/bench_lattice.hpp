#pragma once
// A dense, deterministic particle set for the micro-benchmarks: a jittered hexagonal (2D) or
// face-centred cubic (3D) lattice of spacing 2 mm with radii in [0.75, 0.9] mm (the closest
// jittered pair is 1.89 mm apart), so that no two particles overlap and each has up to 6 (2D) or 12
// (3D) lattice neighbours within R_i + R_j
// + skin (skin 0.4 mm), as in a packed bed.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granflow/core/vec.hpp"

namespace granflow::bench {

constexpr double kLatticeSpacing = 2.0e-3;
constexpr double kLatticeSkin = 0.4e-3;
constexpr double kLatticeMaxRadius = 0.9e-3;

/// splitmix64 in [0, 1): portable, so every run sees the same set.
inline double unit_random(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

template <int D>
struct LatticeSet {
  std::vector<Vec<D>> x;
  std::vector<double> r;
};

template <int D>
LatticeSet<D> lattice_set(std::size_t n) {
  LatticeSet<D> s;
  s.x.reserve(n);
  s.r.reserve(n);
  std::uint64_t seed = 12345;
  const double a = kLatticeSpacing;
  const double jitter = 0.04 * a;  // keeps the closest pair > 2 R_max apart
  if constexpr (D == 2) {
    const auto nx = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = k % nx, j = k / nx;
      Vec<2> p{};
      p[0] = (static_cast<double>(i) + 0.5 * static_cast<double>(j % 2)) * a;
      p[1] = static_cast<double>(j) * a * std::sqrt(3.0) / 2.0;
      for (int d = 0; d < 2; ++d) p[d] += jitter * (unit_random(seed) - 0.5);
      s.x.push_back(p);
    }
  } else {
    // FCC: a cubic cell of edge a√2 holds 4 sites at nearest-neighbour distance a.
    const double c = a * std::sqrt(2.0);
    const auto nc = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n) / 4.0)));
    const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t cell = k / 4, b = k % 4;
      const std::size_t ix = cell % nc, iy = (cell / nc) % nc, iz = cell / (nc * nc);
      Vec<3> p{};
      p[0] = (static_cast<double>(ix) + basis[b][0]) * c;
      p[1] = (static_cast<double>(iy) + basis[b][1]) * c;
      p[2] = (static_cast<double>(iz) + basis[b][2]) * c;
      for (int d = 0; d < 3; ++d) p[d] += jitter * (unit_random(seed) - 0.5);
      s.x.push_back(p);
    }
  }
  for (std::size_t k = 0; k < n; ++k) s.r.push_back(0.75e-3 + 0.15e-3 * unit_random(seed));
  return s;
}

}  // namespace granflow::bench

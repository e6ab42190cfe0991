#pragma once
// The unsettled bed both DEM benchmarks start from: the paper's bidisperse mixture (1.6 and
// 3.0 mm, 3:2 by mass) dropped into an open box about 4 bed heights wide (2D) or square in
// x–z (3D), with the paper's contact parameters and Δt.
#include <cmath>
#include <cstddef>

#include "granflow/dem/dem_system.hpp"
#include "granflow/dem/packing.hpp"
#include "granflow/dem/restitution.hpp"

namespace granflow::bench {

template <int D>
dem::DemSystem<D> bed(std::size_t n, dem::ListMode list, int threads) {
  using namespace dem;
  const Material al{5.84e6, 0.3, 2700};
  ContactSettings c;
  c.friction = 0.4;
  c.rolling_friction = 0.05;
  c.beta = beta_from_restitution(0.12, "exact");
  DemSettings<D> s;
  s.time_step = 1.25e-5;
  s.gravity = Vec<D>{};
  s.gravity[1] = -9.81;
  s.skin = 0.4e-3;
  s.list = list;
  s.threads = threads;
  DemSystem<D> sys(s);
  sys.add_material(al);
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, al, c);
  const double dmean = 1.9e-3;
  PackingRegion g;
  if constexpr (D == 2) {
    g.x_hi = std::sqrt(static_cast<double>(n) * 4.0) * dmean * 1.1;
  } else {
    g.x_hi = std::cbrt(static_cast<double>(n) * 4.0) * dmean * 1.2;
    g.z_hi = g.x_hi;
  }
  WallSet<D> w;
  for (int k = 0; k < D; ++k)
    for (int side = 0; side < 2; ++side) {
      if (k == 1 && side == 1) continue;  // no lid
      PlaneWall<D> p;
      p.point = Vec<D>{};
      p.point[k] = side ? (k == 0 ? g.x_hi : g.z_hi) : 0.0;
      p.normal = Vec<D>{};
      p.normal[k] = side ? -1.0 : 1.0;
      w.add_plane(p);
    }
  sys.set_walls(w);
  SplitMix64 rng(42);
  const auto radii = mixture_radii<D>({0.0016, 0.003}, {0.6, 0.4}, n, rng);
  const auto pos = shelf_positions<D>(radii, g, rng);
  for (std::size_t i = 0; i < n; ++i) sys.add_particle(pos[i], radii[i], 0);
  return sys;
}

}  // namespace granflow::bench

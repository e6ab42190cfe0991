#pragma once
// The unsettled bed both DEM benchmarks start from: the paper's bidisperse mixture (1.6 and
// 3.0 mm, 3:2 by mass) dropped into an open box about 4 bed heights wide (2D) or square in
// x–z (3D), with the paper's contact parameters and Δt. `tiled_bed` lays copies of a settled
// bed side by side in one wider box (the scaling series beyond N = 3e4, where settling a bed of
// its own would take longer than the run), whole or one rank's brick of it.
#include <cmath>
#include <cstddef>
#include <functional>

#include "granflow/dem/dem_system.hpp"
#include "granflow/dem/packing.hpp"
#include "granflow/dem/restitution.hpp"

namespace granflow::bench {

/// Side of the open box of an N-particle bed (x, and z in 3D).
template <int D>
double bed_side(std::size_t n) {
  const double dmean = 1.9e-3;
  if constexpr (D == 2)
    return std::sqrt(static_cast<double>(n) * 4.0) * dmean * 1.1;
  else
    return std::cbrt(static_cast<double>(n) * 4.0) * dmean * 1.2;
}

/// The system with the paper's material and the open box [0, x_hi] (× [0, z_hi] in 3D), no
/// particles.
template <int D>
dem::DemSystem<D> bed_system(double x_hi, double z_hi, dem::ListMode list, int threads) {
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
  WallSet<D> w;
  for (int k = 0; k < D; ++k)
    for (int side = 0; side < 2; ++side) {
      if (k == 1 && side == 1) continue;  // no lid
      PlaneWall<D> p;
      p.point = Vec<D>{};
      p.point[k] = side ? (k == 0 ? x_hi : z_hi) : 0.0;
      p.normal = Vec<D>{};
      p.normal[k] = side ? -1.0 : 1.0;
      w.add_plane(p);
    }
  sys.set_walls(w);
  return sys;
}

template <int D>
dem::DemSystem<D> bed(std::size_t n, dem::ListMode list, int threads) {
  using namespace dem;
  PackingRegion g;
  g.x_hi = bed_side<D>(n);
  if constexpr (D == 3) g.z_hi = g.x_hi;
  DemSystem<D> sys = bed_system<D>(g.x_hi, g.z_hi, list, threads);
  SplitMix64 rng(42);
  const auto radii = mixture_radii<D>({0.0016, 0.003}, {0.6, 0.4}, n, rng);
  const auto pos = shelf_positions<D>(radii, g, rng);
  for (std::size_t i = 0; i < n; ++i) sys.add_particle(pos[i], radii[i], 0);
  return sys;
}

/// f(x, r, v, w) for each particle of kx × kz copies (kz = 1 in 2D) of the settled bed `tile`
/// (of n_tile particles, box side bed_side(n_tile)), side by side in x (and z), in id order.
template <int D, class F>
void for_each_tiled(const dem::DemSystem<D>& tile, std::size_t n_tile, int kx, int kz, F&& f) {
  const double side = bed_side<D>(n_tile);
  const auto& p = tile.particles();
  for (int a = 0; a < kx; ++a)
    for (int b = 0; b < (D == 3 ? kz : 1); ++b)
      for (std::size_t i = 0; i < p.size(); ++i) {
        Vec<D> x = p.x[i];
        x[0] += a * side;
        if constexpr (D == 3) x[2] += b * side;
        f(x, p.r[i], p.v[i], p.w[i]);
      }
}

/// The tiles of for_each_tiled in one box kx (× kz) tiles wide, positions, velocities and spins
/// copied; contact history starts at zero. With `keep`, only the particles at positions it
/// accepts (a rank's brick), each with its id in the whole bed.
template <int D>
dem::DemSystem<D> tiled_bed(const dem::DemSystem<D>& tile, std::size_t n_tile, int kx, int kz,
                            dem::ListMode list, int threads,
                            const std::function<bool(const Vec<D>&)>& keep = {}) {
  const double side = bed_side<D>(n_tile);
  auto sys = bed_system<D>(kx * side, kz * side, list, threads);
  std::size_t n = 0;
  for_each_tiled(tile, n_tile, kx, kz, [&](const Vec<D>& x, double, const Vec<D>&, const Rot<D>&) {
    n += !keep || keep(x);
  });
  sys.reserve_particles(n);
  for_each_tiled(tile, n_tile, kx, kz,
                 [&](const Vec<D>& x, double r, const Vec<D>& v, const Rot<D>& w) {
                   if (!keep || keep(x))
                     sys.add_particle(x, r, 0, v, w);
                   else
                     sys.skip_id();
                 });
  return sys;
}

}  // namespace granflow::bench

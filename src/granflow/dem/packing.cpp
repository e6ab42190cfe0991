#include "granflow/dem/packing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granflow::dem {

template <int D>
static double volume_of(double d) {
  return D == 2 ? M_PI * d * d / 4.0 : M_PI * d * d * d / 6.0;
}

template <int D>
std::vector<double> mixture_radii(const std::vector<double>& diameters,
                                  const std::vector<double>& mass_fractions, std::size_t count,
                                  SplitMix64& rng) {
  const std::size_t k = diameters.size();
  std::vector<double> number(k);
  double total = 0.0;
  for (std::size_t a = 0; a < k; ++a)
    total += number[a] = mass_fractions[a] / volume_of<D>(diameters[a]);
  std::vector<double> radii;
  radii.reserve(count);
  double cumulative = 0.0;
  std::size_t placed = 0;
  for (std::size_t a = 0; a < k; ++a) {
    cumulative += number[a] / total;
    const auto upto =
        a + 1 == k ? count : static_cast<std::size_t>(std::llround(cumulative * count));
    for (; placed < upto; ++placed) radii.push_back(0.5 * diameters[a]);
  }
  for (std::size_t i = radii.size(); i > 1; --i)  // Fisher–Yates
    std::swap(radii[i - 1], radii[rng.next() % i]);
  return radii;
}

template <int D>
double mixture_mean_volume(const std::vector<double>& diameters,
                           const std::vector<double>& mass_fractions) {
  double n = 0.0, v = 0.0;
  for (std::size_t a = 0; a < diameters.size(); ++a) {
    const double na = mass_fractions[a] / volume_of<D>(diameters[a]);
    n += na;
    v += na * volume_of<D>(diameters[a]);
  }
  return v / n;
}

template <int D>
std::vector<Vec<D>> shelf_positions(const std::vector<double>& radii, const PackingRegion& g,
                                    SplitMix64& rng) {
  double dmin = 1e300, dmax = 0.0;
  for (double r : radii) {
    dmin = std::min(dmin, 2 * r);
    dmax = std::max(dmax, 2 * r);
  }
  const double gap = 0.05 * dmin;
  std::vector<Vec<D>> out(radii.size());
  std::size_t i = 0;
  double y0 = g.y_floor + gap;
  const double row_h = dmax + gap;
  std::size_t guard = 0;
  while (i < radii.size()) {
    if (++guard > 10000000) throw std::runtime_error("packing insertion did not converge");
    // Horizontal extent of this layer.
    double x_lo = g.x_lo, x_hi = g.x_hi;
    if (g.circle) {
      const double ymax = std::max(std::abs(y0), std::abs(y0 + dmax));
      const double rr = g.radius - gap;
      const double c2 = rr * rr - ymax * ymax;
      if (y0 > g.radius) throw std::runtime_error("the particles do not fit in the drum");
      const double c = c2 > 0.0 ? std::sqrt(c2) : 0.0;
      x_lo = -c;
      x_hi = c;
    }
    const int zrows =
        D == 3 ? std::max(1, static_cast<int>(std::floor((g.z_hi - g.z_lo - gap) / row_h))) : 1;
    for (int zr = 0; zr < zrows && i < radii.size(); ++zr) {
      double cx = x_lo + gap;
      while (i < radii.size()) {
        const double r = radii[i];
        const double jitter = 0.5 * gap * rng.uniform();
        if (cx + 2 * r + jitter > x_hi - gap) break;
        Vec<D> p{};
        p[0] = cx + jitter + r;
        p[1] = y0 + r + 0.5 * gap * rng.uniform();
        // 3D: anywhere across its z slot (width d_max), so that the rows are not flat
        // layers that never touch each other or the side walls (a slab of stacked 2D beds).
        if constexpr (D == 3) p[2] = g.z_lo + gap + row_h * zr + r + (dmax - 2 * r) * rng.uniform();
        out[i++] = p;
        cx = p[0] + r + gap;
      }
    }
    y0 += row_h;
  }
  return out;
}

template <int D>
double settle(DemSystem<D>& sys, const SettleSettings& s) {
  auto& set = sys.settings();
  const Vec<D> g_run = set.gravity;
  const double c_run = set.viscous_damping;
  set.gravity = Vec<D>{};
  set.gravity[1] = -s.gravity;
  set.viscous_damping = s.damping;
  const double dt = set.time_step;
  const auto max_steps = static_cast<std::int64_t>(std::ceil(s.max_time / dt));
  const auto min_steps = static_cast<std::int64_t>(std::ceil(s.min_time / dt));
  const std::int64_t check = std::max<std::int64_t>(1, static_cast<std::int64_t>(0.005 / dt));
  std::int64_t k = 0;
  for (; k < max_steps; ++k) {
    sys.step();
    if (k >= min_steps && k % check == 0) {
      double vmax2 = 0.0;
      for (const auto& v : sys.particles().v) vmax2 = std::max(vmax2, norm2(v));
      if (vmax2 < s.rest_speed * s.rest_speed) break;
    }
  }
  set.gravity = g_run;
  set.viscous_damping = c_run;
  return k * dt;
}

double circle_fill_level(double r, double area) {
  auto below = [r](double h) {
    return r * r * std::acos(std::clamp(-h / r, -1.0, 1.0)) +
           h * std::sqrt(std::max(0.0, r * r - h * h));
  };
  double lo = -r, hi = r;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (below(mid) < area ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

template <int D>
double compress_bed(DemSystem<D>& sys, const PackingRequest& req) {
  const CompressSettings& cs = req.compress;
  auto& set = sys.settings();
  const Vec<D> g_run = set.gravity;
  const double c_run = set.viscous_damping;
  set.gravity = Vec<D>{};
  set.gravity[1] = -req.settle.gravity;
  set.viscous_damping = req.settle.damping;
  const auto& p = sys.particles();
  double top = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x[i][1] + p.r[i]);
  const double d_max = *std::max_element(req.diameters.begin(), req.diameters.end());
  const double floor_y = req.drum ? -req.radius : 0.0;
  const double depth = D == 3 ? req.thickness : set.rod_length;

  // The walls with the lid added after the planes (the drum, if any, stays last).
  const WallSet<D> base = sys.walls();
  const int np = static_cast<int>(base.planes().size());
  WallSet<D> with_lid;
  for (const auto& pl : base.planes()) with_lid.add_plane(pl);
  PlaneWall<D> lid;
  lid.name = "packing_lid";
  lid.point[1] = top;
  lid.normal[1] = -1.0;
  with_lid.add_plane(lid);
  if (base.drum().present) with_lid.set_drum(base.drum());
  std::vector<int> to_lid(with_lid.count()), back(base.count());
  for (int k = 0; k < with_lid.count(); ++k) to_lid[k] = k < np ? k : (k == np ? -1 : k - 1);
  for (int k = 0; k < base.count(); ++k) back[k] = k < np ? k : k + 1;
  sys.replace_walls(with_lid, to_lid);

  const double dt = set.time_step;
  const std::int64_t check = std::max<std::int64_t>(1, static_cast<std::int64_t>(0.0005 / dt));
  double y = top;
  Vec<D> at{}, vel{};
  vel[1] = -cs.speed;
  for (std::int64_t k = 1;; ++k) {
    y -= cs.speed * dt;
    at[1] = y;
    sys.move_plane(np, at, vel);
    sys.step();
    if (k % check) continue;
    const double width =
        req.drum ? 2.0 * std::sqrt(std::max(0.0, req.radius * req.radius - y * y)) : req.width;
    if (sys.wall_normal_force(np) >= cs.pressure * width * depth) break;
    if (y < floor_y + 2.0 * d_max)
      throw std::runtime_error("the packing lid reached the floor before the pressure " +
                               std::to_string(cs.pressure) +
                               " Pa; lower dem.packing.compress_pressure");
  }
  sys.move_plane(np, at, Vec<D>{});  // held in place
  const auto hold = static_cast<std::int64_t>(std::llround(cs.hold_time / dt));
  for (std::int64_t k = 0; k < hold; ++k) sys.step();
  sys.replace_walls(base, back);
  set.gravity = g_run;
  set.viscous_damping = c_run;
  return y;
}

template <int D>
void pack(DemSystem<D>& sys, const PackingRequest& req) {
  SplitMix64 rng(0x6772616e666c6f77ULL ^ req.seed);
  const double mean_vol = mixture_mean_volume<D>(req.diameters, req.mass_fractions);
  const double phi = D == 2 ? 0.80 : 0.58;  // estimated packing fraction of the settled bed
  const double depth = D == 3 ? req.thickness : 1.0;
  const double d_max = *std::max_element(req.diameters.begin(), req.diameters.end());
  PackingRegion region;
  double target_volume, trim_level;
  if (req.drum) {
    const double area = req.fill_fraction * M_PI * req.radius * req.radius;
    trim_level = circle_fill_level(req.radius, area);
    target_volume = area * depth;
    region.circle = true;
    region.radius = req.radius;
    region.y_floor = -req.radius;
  } else {
    trim_level = req.height;
    target_volume = req.width * req.height * depth;
    region.x_hi = req.width;
  }
  region.z_hi = req.thickness;
  const auto count =
      static_cast<std::size_t>(std::ceil(req.overfill * phi * target_volume / mean_vol));
  const auto radii = mixture_radii<D>(req.diameters, req.mass_fractions, count, rng);
  const auto pos = shelf_positions<D>(radii, region, rng);
  for (std::size_t i = 0; i < radii.size(); ++i) sys.add_particle(pos[i], radii[i], req.material);
  sys.set_time(-1000.0);
  settle(sys, req.settle);
  if (req.compress.enabled) compress_bed(sys, req);
  const auto& p = sys.particles();
  double top = -1e300;
  for (const auto& x : p.x) top = std::max(top, x[1]);
  if (top < trim_level - 0.5 * d_max)
    throw std::runtime_error("the settled bed reaches only y = " + std::to_string(top) +
                             " m, below the target level " + std::to_string(trim_level) +
                             " m; raise dem.packing.overfill");
  std::vector<bool> keep(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) keep[i] = p.x[i][1] <= trim_level;
  sys.remove_if_not(keep);
  const auto relax =
      static_cast<std::int64_t>(std::llround(req.relax_time / sys.settings().time_step));
  for (std::int64_t k = 0; k < relax; ++k) sys.step();
  sys.reset_clock();
}

template void pack<2>(DemSystem<2>&, const PackingRequest&);
template void pack<3>(DemSystem<3>&, const PackingRequest&);

template std::vector<double> mixture_radii<2>(const std::vector<double>&,
                                              const std::vector<double>&, std::size_t, SplitMix64&);
template std::vector<double> mixture_radii<3>(const std::vector<double>&,
                                              const std::vector<double>&, std::size_t, SplitMix64&);
template double mixture_mean_volume<2>(const std::vector<double>&, const std::vector<double>&);
template double mixture_mean_volume<3>(const std::vector<double>&, const std::vector<double>&);
template std::vector<Vec<2>> shelf_positions<2>(const std::vector<double>&, const PackingRegion&,
                                                SplitMix64&);
template std::vector<Vec<3>> shelf_positions<3>(const std::vector<double>&, const PackingRegion&,
                                                SplitMix64&);
template double settle<2>(DemSystem<2>&, const SettleSettings&);
template double compress_bed<2>(DemSystem<2>&, const PackingRequest&);
template double compress_bed<3>(DemSystem<3>&, const PackingRequest&);
template double settle<3>(DemSystem<3>&, const SettleSettings&);

}  // namespace granflow::dem

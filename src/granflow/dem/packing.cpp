#include "granflow/dem/packing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "granflow/dem/heightmap_insertion.hpp"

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

namespace {

/// Sums and maxima over the whole bed: this system's alone, or over the ranks.
template <int D>
double sum_over(const PackingRanks<D>* ranks, double v) {
  return ranks != nullptr ? ranks->sum(v) : v;
}
template <int D>
double max_over(const PackingRanks<D>* ranks, double v) {
  return ranks != nullptr ? ranks->max(v) : v;
}

/// The highest grain centre of the whole bed (−1e300 for none).
template <int D>
double top_centre(const DemSystem<D>& sys, const PackingRanks<D>* ranks) {
  const auto& p = sys.particles();
  double top = -1e300;
  for (std::size_t i = 0; i < sys.owned(); ++i) top = std::max(top, p.x[i][1]);
  return max_over(ranks, top);
}

/// How fast the grains move: the fastest's speed and the kinetic energy.
template <int D>
struct Motion {
  double max_speed = 0.0, kinetic_energy = 0.0, rms_speed = 0.0;
  std::size_t particles = 0;
};

template <int D>
Motion<D> motion(const DemSystem<D>& sys, const PackingRanks<D>* ranks) {
  const auto& p = sys.particles();
  double v2 = 0.0, k = 0.0, m = 0.0;
  for (std::size_t i = 0; i < sys.owned(); ++i) {
    const double s2 = norm2(p.v[i]);
    v2 = std::max(v2, s2);
    k += 0.5 * p.m[i] * s2;
    m += p.m[i];
  }
  v2 = max_over(ranks, v2);
  k = sum_over(ranks, k);
  m = sum_over(ranks, m);
  const auto n = static_cast<std::size_t>(sum_over(ranks, static_cast<double>(sys.owned())));
  return {std::sqrt(v2), k, m > 0.0 ? std::sqrt(2.0 * k / m) : 0.0, n};
}

/// Steps between the rest tests and reports: about every 0.5 ms of simulated time, so a test
/// (one pass over the grains) costs little beside the steps.
template <int D>
std::int64_t check_every(const DemSystem<D>& sys) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(0.0005 / sys.settings().time_step));
}

/// One phase of the packing as the observer sees it.
template <int D>
class Phase {
 public:
  Phase(const DemSystem<D>& sys, const PackingRanks<D>* ranks, const PackingObserver& observer,
        const char* name, double end_time, bool end_is_bound)
      : sys_(sys), ranks_(ranks), observer_(observer), t0_(sys.time()), k0_(sys.step_index()) {
    status_.phase = name;
    status_.end_time = end_time;
    status_.end_is_bound = end_is_bound;
    status_.begins = true;
    report(motion(sys, ranks));
  }
  const PackingRanks<D>* ranks() const { return ranks_; }
  void report(const Motion<D>& m) {
    if (!observer_) return;
    status_.time = sys_.time() - t0_;
    status_.step = sys_.step_index() - k0_;
    status_.max_speed = m.max_speed;
    status_.kinetic_energy = m.kinetic_energy;
    status_.particles = m.particles;
    observer_(status_);
    status_.begins = false;
  }

 private:
  const DemSystem<D>& sys_;
  const PackingRanks<D>* ranks_;
  const PackingObserver& observer_;
  PackingStatus status_;
  double t0_;
  std::int64_t k0_;
};

/// Steps under the current settings for at least min_time and at most max_time, until the rms
/// speed is below rest_speed (never, if rest_speed is 0). Returns the simulated time.
template <int D>
double run_until_rest(DemSystem<D>& sys, Phase<D>& phase, double min_time, double max_time,
                      double rest_speed) {
  const double dt = sys.settings().time_step;
  const auto max_steps = static_cast<std::int64_t>(std::llround(max_time / dt));
  const auto min_steps = static_cast<std::int64_t>(std::ceil(min_time / dt));
  const std::int64_t check = check_every(sys);
  std::int64_t k = 0;
  while (k < max_steps) {
    sys.step();
    ++k;
    if (k % check && k < max_steps) continue;
    const Motion<D> m = motion(sys, phase.ranks());
    phase.report(m);
    if (k >= min_steps && m.rms_speed < rest_speed) break;
  }
  return static_cast<double>(k) * dt;
}

}  // namespace

template <int D>
double settle(DemSystem<D>& sys, const SettleSettings& s, const PackingObserver& observer,
              const PackingRanks<D>* ranks) {
  auto& set = sys.settings();
  const Vec<D> g_run = set.gravity;
  const double c_run = set.viscous_damping;
  set.gravity = Vec<D>{};
  set.gravity[1] = -s.gravity;
  set.viscous_damping = s.damping;
  Phase<D> phase(sys, ranks, observer, "settle", s.max_time, true);
  const double t = run_until_rest(sys, phase, s.min_time, s.max_time, s.rest_speed);
  set.gravity = g_run;
  set.viscous_damping = c_run;
  return t;
}

namespace {

/// Relaxes the bed under the run's own gravity (req.relax).
template <int D>
void relax(DemSystem<D>& sys, const RelaxSettings& r, const PackingObserver& observer,
           const PackingRanks<D>* ranks) {
  auto& set = sys.settings();
  const double c_run = set.viscous_damping;
  set.viscous_damping = r.damping;
  Phase<D> phase(sys, ranks, observer, "relax", r.time, r.until_rest);
  run_until_rest(sys, phase, r.until_rest ? r.min_time : r.time, r.time,
                 r.until_rest ? r.rest_speed : 0.0);
  set.viscous_damping = c_run;
}

}  // namespace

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
double compress_bed(DemSystem<D>& sys, const PackingRequest& req, const PackingRanks<D>* ranks) {
  const CompressSettings& cs = req.compress;
  auto& set = sys.settings();
  const Vec<D> g_run = set.gravity;
  const double c_run = set.viscous_damping;
  set.gravity = Vec<D>{};
  set.gravity[1] = -req.settle.gravity;
  set.viscous_damping = req.settle.damping;
  const auto& p = sys.particles();
  double top = -1e300;
  for (std::size_t i = 0; i < sys.owned(); ++i) top = std::max(top, p.x[i][1] + p.r[i]);
  top = max_over(ranks, top);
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
  const std::int64_t check = check_every(sys);
  double y = top;
  Vec<D> at{}, vel{};
  vel[1] = -cs.speed;
  {
    // The lid's travel ends at the target pressure, not known beforehand: no ETA.
    Phase<D> phase(sys, ranks, req.observer, "compress", std::nan(""), false);
    for (std::int64_t k = 1;; ++k) {
      y -= cs.speed * dt;
      at[1] = y;
      sys.move_plane(np, at, vel);
      sys.step();
      if (k % check) continue;
      phase.report(motion(sys, ranks));
      const double width =
          req.drum ? 2.0 * std::sqrt(std::max(0.0, req.radius * req.radius - y * y)) : req.width;
      if (sum_over(ranks, sys.wall_normal_force(np)) >= cs.pressure * width * depth) break;
      if (y < floor_y + 2.0 * d_max)
        throw std::runtime_error("the packing lid reached the floor before the pressure " +
                                 std::to_string(cs.pressure) +
                                 " Pa; lower dem.packing.compress_pressure");
    }
  }
  sys.move_plane(np, at, Vec<D>{});  // held in place
  {
    Phase<D> phase(sys, ranks, req.observer, "compress (lid held)", cs.hold_time, false);
    run_until_rest(sys, phase, cs.hold_time, cs.hold_time, 0.0);
  }
  sys.replace_walls(base, back);
  set.gravity = g_run;
  set.viscous_damping = c_run;
  return y;
}

/// The solid volume (2D: area) of grain i: its disk or sphere, or its shaped grain.
template <int D>
double grain_volume(const DemSystem<D>& sys, std::size_t i) {
  if (sys.shaped()) return sys.grain_volume(i);
  return volume_of<D>(2.0 * sys.particles().r[i]);
}

template <int D>
void column_height(const DemSystem<D>& sys, const PackingRequest& req, double& height,
                   double& fraction, const PackingRanks<D>* ranks) {
  const auto& p = sys.particles();
  const double d = *std::max_element(req.diameters.begin(), req.diameters.end());
  const double depth = D == 3 ? req.thickness : 1.0;
  const double top = std::max(0.0, top_centre(sys, ranks));
  double solid = 0.0, inside = 0.0;
  // The window ends 3d below the bed's top, or below the target height if the bed is higher
  // (an untrimmed bed: its loose surface layers are not the column's). A column too narrow or
  // too short for a window a grain wide and tall (under 5d wide or 6d high) is measured whole:
  // its solid fraction then counts the layers at the walls and the surface.
  double x0 = 2 * d, x1 = req.width - 2 * d, y0 = 2 * d;
  double y1 = std::min(top, req.height) - 3 * d;
  if (x1 - x0 < d || y1 - y0 < d) {
    x0 = y0 = 0.0;
    x1 = req.width;
    y1 = std::min(top, req.height);
  }
  for (std::size_t i = 0; i < sys.owned(); ++i) {
    const double v = grain_volume(sys, i);
    solid += v;
    if (p.x[i][0] >= x0 && p.x[i][0] < x1 && p.x[i][1] >= y0 && p.x[i][1] < y1) inside += v;
  }
  solid = sum_over(ranks, solid);
  inside = sum_over(ranks, inside);
  const double window = (x1 - x0) * (y1 - y0) * depth;
  fraction = x1 > x0 && y1 > y0 ? inside / window : 0.0;
  height = fraction > 0.0 ? solid / (fraction * req.width * depth) : 0.0;
}

namespace {

/// Removes the grains whose centre lies above `level`.
template <int D>
void trim_above(DemSystem<D>& sys, double level, const PackingObserver& observer,
                const PackingRanks<D>* ranks) {
  const auto& p = sys.particles();
  // Ghosts stay (the last ones, as the decomposition keeps them) until the next step's list
  // build chooses them anew from what their owners kept.
  std::vector<bool> keep(p.size(), true);
  for (std::size_t i = 0; i < sys.owned(); ++i) keep[i] = p.x[i][1] <= level;
  sys.remove_if_not(keep);
  Phase<D> phase(sys, ranks, observer, "trim", 0.0, false);  // reports what is left
}

/// level_holding over the ranks: the lowest centre height Y at which the grains with centres
/// at or below Y hold `solid`, by bisection on Y, each trial's solid summed over the ranks (no
/// rank holds the whole bed to sort it). The trials' solid is a step function of Y that rises
/// at the centres, so the bisection ends, between adjacent doubles, at a grain's centre.
template <int D>
double level_holding_over_ranks(const DemSystem<D>& sys, double solid,
                                const PackingRanks<D>& ranks) {
  const auto& p = sys.particles();
  const std::size_t no = sys.owned();
  std::vector<double> volume(no);  // taken once for the bisection's trials
  for (std::size_t i = 0; i < no; ++i) volume[i] = grain_volume(sys, i);
  const auto solid_below = [&](double y) {
    double v = 0.0;
    for (std::size_t i = 0; i < no; ++i)
      if (p.x[i][1] <= y) v += volume[i];
    return ranks.sum(v);
  };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < no; ++i) {
    lo = std::min(lo, p.x[i][1]);
    hi = std::max(hi, p.x[i][1]);
  }
  lo = -ranks.max(-lo);
  hi = ranks.max(hi);
  if (!(hi >= lo) || solid_below(hi) < solid) return std::numeric_limits<double>::infinity();
  if (solid_below(lo) >= solid) return lo;
  for (;;) {  // solid_below(lo) < solid <= solid_below(hi)
    const double mid = lo + 0.5 * (hi - lo);
    if (!(mid > lo && mid < hi)) return hi;
    (solid_below(mid) < solid ? lo : hi) = mid;
  }
}

/// The level below which the grains' centres hold `solid` of their volume (the lowest first).
template <int D>
double level_holding(const DemSystem<D>& sys, double solid, const PackingRanks<D>* ranks) {
  if (ranks != nullptr) return level_holding_over_ranks(sys, solid, *ranks);
  const auto& p = sys.particles();
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return p.x[a][1] < p.x[b][1] || (p.x[a][1] == p.x[b][1] && p.id[a] < p.id[b]);
  });
  double sum = 0.0;
  for (std::size_t i : order) {
    sum += grain_volume(sys, i);
    if (sum >= solid) return p.x[i][1];
  }
  return std::numeric_limits<double>::infinity();
}

/// Solid fraction of the drum's bed: its grains' volume over the segment below the fill level.
template <int D>
double drum_fraction(const DemSystem<D>& sys, const PackingRequest& req,
                     const PackingRanks<D>* ranks) {
  double solid = 0.0;
  for (std::size_t i = 0; i < sys.owned(); ++i) solid += grain_volume(sys, i);
  solid = sum_over(ranks, solid);
  const double depth = D == 3 ? req.thickness : 1.0;
  return solid / (req.fill_fraction * M_PI * req.radius * req.radius * depth);
}

}  // namespace

template <int D>
PackingReport pack(DemSystem<D>& sys, const PackingRequest& req, PackingRanks<D>* ranks) {
  SplitMix64 rng(0x6772616e666c6f77ULL ^ req.seed);
  // 3D rods of one length, one rod deep (DemSettings::grain_half_length): packed as the 2D
  // problem of their sections, each rod along z in the middle of the slab.
  const bool rods = D == 3 && sys.shaped() && sys.settings().grain_half_length > 0.0;
  const double mean_vol =  // rods: the mean section times the slab's depth, one rod per area
      rods ? mixture_mean_volume<2>(req.diameters, req.mass_fractions) * req.thickness
           : mixture_mean_volume<D>(req.diameters, req.mass_fractions);
  // The estimated packing fraction of the settled bed.
  const double phi = D == 2 || rods ? 0.85 : 0.60;
  const double depth = D == 3 ? req.thickness : 1.0;
  const double d_max = *std::max_element(req.diameters.begin(), req.diameters.end());
  const double d_min = *std::min_element(req.diameters.begin(), req.diameters.end());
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
  PackingReport report;
  {
    const auto radii = rods ? mixture_radii<2>(req.diameters, req.mass_fractions, count, rng)
                            : mixture_radii<D>(req.diameters, req.mass_fractions, count, rng);
    // A column is filled by dropping each grain onto those before it (dense: little to fall);
    // the drum by shelf rows, which follow its circle.
    const double d_min_gap = 0.1 * *std::min_element(req.diameters.begin(), req.diameters.end());
    // Shaped grains are placed by their bounding circles (any orientation then fits).
    std::vector<double> reach = radii;
    for (double& r : reach) r = rods ? sys.section_reach_of(r) : sys.reach_of(r);
    std::vector<Vec<D>> pos;
    if (rods) {  // by their sections' bounding circles, z in the middle of the slab
      const auto xy = req.drum ? shelf_positions<2>(reach, region, rng)
                               : heightmap_positions<2>(reach, region, d_min_gap, rng);
      pos.resize(xy.size());
      for (std::size_t i = 0; i < xy.size(); ++i) {
        pos[i][0] = xy[i][0];
        pos[i][1] = xy[i][1];
        if constexpr (D == 3) pos[i][2] = 0.5 * (region.z_lo + region.z_hi);
      }
    } else {
      pos = req.drum ? shelf_positions<D>(reach, region, rng)
                     : heightmap_positions<D>(reach, region, d_min_gap, rng);
    }
    // On ranks each adds its brick's grains, each with its id in the whole bed.
    if (ranks != nullptr) ranks->cut(sys, pos, radii);
    for (std::size_t i = 0; i < radii.size(); ++i) {
      if (ranks == nullptr || ranks->owns(pos[i]))
        sys.add_particle(pos[i], radii[i], req.material);
      else
        sys.skip_id();
    }
    if (ranks != nullptr) ranks->adopt(sys);
    report.inserted = radii.size();
    Phase<D> phase(sys, ranks, req.observer, "insert", 0.0, false);  // reports what was inserted
  }
  sys.set_time(-1000.0);
  const double t_start = sys.time();
  const std::int64_t k_start = sys.step_index();
  settle(sys, req.settle, req.observer, ranks);
  if (req.compress.enabled) {
    // A compressed bed springs back once the lid is gone: it is measured (and trimmed) only
    // after it has relaxed, as the paper measured its column.
    compress_bed(sys, req, ranks);
    relax(sys, req.relax, req.observer, ranks);
  }
  const double top = top_centre(sys, ranks);
  if (top < trim_level - 0.5 * d_max)
    throw std::runtime_error("the settled bed reaches only y = " + std::to_string(top) +
                             " m, below the target level " + std::to_string(trim_level) +
                             " m; raise dem.packing.overfill");
  if (req.drum) {
    trim_above(sys, trim_level, req.observer, ranks);
    relax(sys, req.relax, req.observer, ranks);
    report.trims = 1;
    report.height = trim_level;
    report.packing_fraction = drum_fraction(sys, req, ranks);
  } else {
    // Keep the lowest grains up to the solid of a block W × H at the bed's fraction, relax,
    // measure, and trim again at the new fraction until the mean height is within half a small
    // grain of the target. The first trim keeps two large grains more: the bed still compacts
    // (by about 3 % of its height at rest speed 0.02 m/s) or springs back (compressed) as it
    // relaxes, and a trimmed grain cannot come back.
    const double tolerance = 0.5 * d_min;
    double target = req.height + 2.0 * d_max;
    column_height(sys, req, report.height, report.packing_fraction, ranks);
    if (report.height < req.height)
      throw std::runtime_error("the settled bed holds the solid of a column only " +
                               std::to_string(report.height) + " m high, below the target " +
                               std::to_string(req.height) + " m; raise dem.packing.overfill");
    for (int round = 1; round <= std::max(1, req.max_trims); ++round) {
      const double solid = report.packing_fraction * req.width * target * depth;
      trim_above(sys, level_holding(sys, solid, ranks), req.observer, ranks);
      relax(sys, req.relax, req.observer, ranks);
      column_height(sys, req, report.height, report.packing_fraction, ranks);
      report.trims = round;
      if (report.height <= req.height + tolerance) break;
      target = req.height;
    }
  }
  report.particles = static_cast<std::size_t>(sum_over(ranks, static_cast<double>(sys.owned())));
  const double pair_contacts =
      sum_over(ranks, static_cast<double>(sys.contact_stats().pair_contacts));
  report.mean_contacts =
      report.particles > 0 ? 2.0 * pair_contacts / static_cast<double>(report.particles) : 0.0;
  report.simulated_time = sys.time() - t_start;
  report.steps = sys.step_index() - k_start;
  sys.reset_clock();
  return report;
}

template PackingReport pack<2>(DemSystem<2>&, const PackingRequest&, PackingRanks<2>*);
template PackingReport pack<3>(DemSystem<3>&, const PackingRequest&, PackingRanks<3>*);
template void column_height<2>(const DemSystem<2>&, const PackingRequest&, double&, double&,
                               const PackingRanks<2>*);
template void column_height<3>(const DemSystem<3>&, const PackingRequest&, double&, double&,
                               const PackingRanks<3>*);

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
template double settle<2>(DemSystem<2>&, const SettleSettings&, const PackingObserver&,
                          const PackingRanks<2>*);
template double compress_bed<2>(DemSystem<2>&, const PackingRequest&, const PackingRanks<2>*);
template double compress_bed<3>(DemSystem<3>&, const PackingRequest&, const PackingRanks<3>*);
template double settle<3>(DemSystem<3>&, const SettleSettings&, const PackingObserver&,
                          const PackingRanks<3>*);

}  // namespace granflow::dem

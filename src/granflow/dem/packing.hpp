#pragma once
// Packing preparation (docs/dem.md "Packing"): a deterministic mixture is inserted without
// overlap above the container's floor (shelf rows), settled under gravity until it is at rest,
// optionally compressed by a lid (the paper's step), trimmed to the target level, and relaxed.
// Container-agnostic: the caller gives the box or the circle to fill and the level to trim at.
#include <cstdint>
#include <functional>
#include <vector>

#include "granflow/core/binary_io.hpp"
#include "granflow/dem/dem_system.hpp"

namespace granflow::dem {

/// splitmix64: a portable generator so that a packing is the same on every platform.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t s_;
};

/// The radii of `count` particles with the given diameters and mass fractions: exact counts
/// (number fraction ∝ w_k / d_k^D), shuffled with `rng`.
template <int D>
std::vector<double> mixture_radii(const std::vector<double>& diameters,
                                  const std::vector<double>& mass_fractions, std::size_t count,
                                  SplitMix64& rng);

/// Mean particle volume (2D: area) of the mixture.
template <int D>
double mixture_mean_volume(const std::vector<double>& diameters,
                           const std::vector<double>& mass_fractions);

struct PackingRegion {
  bool circle = false;  // false: box [x_lo, x_hi] (× [z_lo, z_hi] in 3D); true: circle
  double x_lo = 0.0, x_hi = 0.0;
  double z_lo = 0.0, z_hi = 0.0;
  double radius = 0.0;   // circle about the origin
  double y_floor = 0.0;  // first row base (box: the floor; circle: −radius)
};

/// Shelf insertion: rows of touching-free particles from the floor up, gap ~5 % of the
/// smallest diameter plus a random jitter. Returns the centres (same order as `radii`).
template <int D>
std::vector<Vec<D>> shelf_positions(const std::vector<double>& radii, const PackingRegion& region,
                                    SplitMix64& rng);

/// What a packing reports as it goes (the progress line): its phase ("insert", "settle",
/// "compress", "relax", "trim"), the time and steps since the phase began, how it ends, and how
/// fast the grains still move.
struct PackingStatus {
  const char* phase = "";
  bool begins = false;          // the phase's first report
  double time = 0.0;            // s simulated since the phase began
  double end_time = 0.0;        // s: the phase's length, its longest (end_is_bound), or NaN
  bool end_is_bound = false;    // the phase may end earlier (at rest)
  std::int64_t step = 0;        // steps since the phase began
  double max_speed = 0.0;       // m/s: the fastest grain
  double kinetic_energy = 0.0;  // J (2D: of rods of the rod length)
  std::size_t particles = 0;    // grains in the bed (on all ranks)
};
using PackingObserver = std::function<void(const PackingStatus&)>;

/// The bed counts as at rest when its kinetic energy is that of all its grains moving at
/// `rest_speed`: the rms speed √(2K/M) is below it (a few rattlers may still move faster).
struct SettleSettings {
  double gravity = 9.81;     // m/s², along −y
  double damping = 0.0;      // 1/s global drag while settling
  double max_time = 1.0;     // s
  double min_time = 0.05;    // s
  double rest_speed = 0.02;  // m/s: rms speed below which the bed is at rest
};

/// The relaxation under the run's own gravity after each trim.
struct RelaxSettings {
  double time = 0.1;         // s: its length, or its longest with until_rest
  double damping = 0.0;      // 1/s global drag (no force on a bed at rest: the same equilibrium)
  bool until_rest = true;    // end once the rms speed is below rest_speed (after min_time)
  double min_time = 0.01;    // s
  double rest_speed = 0.02;  // m/s
};

/// The compression step of the paper (a wall with its normal along y pressing the settled bed):
/// a lid plane starts at the top of the bed and moves down at `speed` until the pressure on it
/// (normal force / (width × depth)) reaches `pressure`, is held there for `hold_time` under the
/// settling gravity and drag, and is removed.
struct CompressSettings {
  bool enabled = false;
  double pressure = 2000.0;  // Pa
  double speed = 0.05;       // m/s
  double hold_time = 0.05;   // s
};

/// A packing spread over the ranks of a domain decomposition (parallel/packing_bricks.hpp):
/// each rank inserts, settles, compresses and relaxes the grains of its brick as a distributed
/// run steps them, and what the packing decides from the whole bed (at rest, the lid's force,
/// the heights, the trim level, the report) is reduced over the ranks, so that every rank takes
/// the same decisions at the same steps.
template <int D>
class PackingRanks {
 public:
  virtual ~PackingRanks() = default;
  /// The bricks for the inserted grains (centres and radii, the same on every rank), with the
  /// settings of `like` (no particles).
  virtual void cut(const DemSystem<D>& like, const std::vector<Vec<D>>& x,
                   const std::vector<double>& r) = 0;
  /// Whether the grain at x belongs to this rank's brick (after cut).
  virtual bool owns(const Vec<D>& x) const = 0;
  /// `s` holds the inserted grains this rank owns: its ghosts are chosen, its list built, and
  /// its steps go through the decomposition from now on.
  virtual void adopt(DemSystem<D>& s) = 0;
  /// The sum over the ranks, the same bits on every rank.
  virtual double sum(double v) const = 0;
  virtual double max(double v) const = 0;
  /// The number of ranks.
  virtual int size() const = 0;
  /// Rank 0 writes the packed bed, of which `s` holds this rank's share, to `out` as one whole
  /// system (save_state's format; collective).
  virtual void write_state(BinaryWriter& out, const DemSystem<D>& s) const = 0;
};

/// Runs `sys` until at rest (or max_time). Returns the simulated time.
template <int D>
double settle(DemSystem<D>& sys, const SettleSettings& s, const PackingObserver& observer = {},
              const PackingRanks<D>* ranks = nullptr);

/// A whole packing of one of the paper's containers.
struct PackingRequest {
  bool drum = false;
  double width = 0.0, height = 0.0;               // column: fill [0, width] up to height
  double radius = 0.0, fill_fraction = 0.0;       // drum about the origin
  double thickness = 0.0;                         // 3D slab in z
  std::vector<double> diameters, mass_fractions;  // scaled diameters
  std::uint64_t seed = 1;
  SettleSettings settle;
  CompressSettings compress;
  RelaxSettings relax;
  double overfill = 1.15;  // inserted / estimated needed
  int material = 0;
  int max_trims = 5;         // column: trim + relax rounds at most
  PackingObserver observer;  // told every few steps how the packing goes (may be empty)
};

/// What the packing made (log.txt, summary.json).
struct PackingReport {
  std::size_t inserted = 0, particles = 0;
  double height = 0.0;            // m: the column's mean height (the drum: its fill level)
  double packing_fraction = 0.0;  // solid fraction (the column: of its interior window)
  double mean_contacts = 0.0;     // 2 × particle–particle contacts / particles
  int trims = 0;                  // trim + relax rounds
  double simulated_time = 0.0;    // s, all phases
  std::int64_t steps = 0;
};

/// The column's solid fraction φ = Σ V / window volume over the grains whose centre lies in
/// the window [2d, W − 2d] × [2d, min(top, H) − 3d] (× the slab in 3D; d the largest diameter,
/// top the highest centre, H the target height), away from the walls and the surface, or
/// [0, W] × [0, min(top, H)] where that window would be under d wide or tall; and its
/// mean height Σ V / (φ W depth),
/// that of a flat block of the bed's solid at that fraction (the run's deposit area / W).
template <int D>
void column_height(const DemSystem<D>& sys, const PackingRequest& req, double& height,
                   double& fraction, const PackingRanks<D>* ranks = nullptr);

/// Inserts, settles, compresses (if req.compress.enabled), trims (centres above the column
/// height / the drum's fill level go) and relaxes, at negative times (the gate stands, the drum
/// is still). A column is trimmed and relaxed again until its mean height is at most half a
/// small grain above the target (req.max_trims rounds at most). Returns with the clock at zero.
/// `sys` holds the walls and materials and no particles. With `ranks`, every rank calls it and
/// `sys` ends with this rank's brick of the bed (and its ghosts). Throws std::runtime_error if
/// the container cannot be filled (on every rank alike).
template <int D>
PackingReport pack(DemSystem<D>& sys, const PackingRequest& req, PackingRanks<D>* ranks = nullptr);

/// Runs the compression step on a settled bed in `sys` (see CompressSettings); the pressure
/// is over the width of the container at the lid (`req`: the column's width, the drum's
/// chord) times the depth (2D: the rod length; 3D: the slab thickness). Returns the lid's
/// lowest level. Throws std::runtime_error if the lid nears the floor before the target.
template <int D>
double compress_bed(DemSystem<D>& sys, const PackingRequest& req,
                    const PackingRanks<D>* ranks = nullptr);

/// Level y below which the circle of radius r about the origin has area `area`.
double circle_fill_level(double r, double area);

}  // namespace granflow::dem

#pragma once
// A free-surface profile y = S(x) sampled at increasing x, and the operations on it.
#include <string>
#include <vector>

#include "granflow/core/frame.hpp"
#include "granflow/core/rank_reduction.hpp"

namespace granflow {

/// A piecewise-linear curve through (x[i], y[i]); outside [x.front(), x.back()] it is 0.
struct Profile {
  std::vector<double> x;  // increasing
  std::vector<double> y;
};

/// PHYSICS.md §4: highest particle top (y + extent) in each x bin of width `bin_width` over
/// [x_min, x_max); empty bins give 0. A particle is in its centre's bin and in every bin whose
/// centre lies within its half-width (so bins narrower than the largest grains have no holes, and
/// the toe is the last grain's edge). The profile holds the bin centres plus the two ends x_min
/// and x_max, which carry the first and last bin's value, so that ∫ S dx spans [x_min, x_max]
/// (a deposit against a wall at x_min keeps its full height at the wall). A last partial bin is
/// kept. `ranks` combines the frame's parts on the processes of a distributed run. Throws
/// InputError if bin_width <= 0 or x_max <= x_min.
Profile free_surface(const ParticleFrame& frame, double bin_width, double x_min, double x_max,
                     const RankReduction& ranks = whole_system());
/// Largest x where S(x) > threshold (linear interpolation to the crossing); x_min if none.
double runout(const Profile& p, double threshold);
/// The toe of the deposit that holds together from the first point: walking in +x, the last
/// down-crossing of `threshold` (interpolated) before a stretch longer than `max_gap` where
/// S <= threshold. Grains thrown ahead of the front, beyond such a gap, are not the deposit.
/// With max_gap = ∞ it equals runout(). x_min (the first point) if S is nowhere above.
double runout_connected(const Profile& p, double threshold, double max_gap);
/// S at x by linear interpolation (0 outside).
double height_at(const Profile& p, double x);
/// ∫ S dx (trapezoidal).
double area(const Profile& p);
/// D = ∫|S_a − S_b| dx on the union grid of both, each interpolated, 0 outside (PHYSICS.md §4).
/// Exact for the two piecewise-linear curves: intervals where the difference changes sign are
/// split at the crossing.
double discrepancy(const Profile& a, const Profile& b);
/// Reads a CSV of x,y rows (lines starting with # and a non-numeric header are skipped).
/// With a header naming columns `x` and `y`, those columns are used; with a `time` column too
/// (a run's surface.csv), only the rows of the last time are kept. Rows are sorted by x; equal x
/// keep the highest y (a vertical edge's top). Throws InputError with the path and line for
/// malformed content or fewer than two points.
Profile read_profile_csv(const std::string& path);
/// The smallest particle width in x (2 × smallest half-width, `frame.half_widths` where given,
/// else the extents: DEM's smallest diameter, SPH's Δx): the default bin width (PHYSICS.md §4).
/// `ranks` combines the frame's parts on the processes of a distributed run. Throws
/// InputError for an empty frame.
double default_bin_width(const ParticleFrame& frame, const RankReduction& ranks = whole_system());

}  // namespace granflow

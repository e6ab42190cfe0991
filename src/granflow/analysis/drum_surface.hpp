#pragma once
// The rotating drum's free surface and its statistics (PHYSICS.md §4, docs/measures.md).
// Coordinates are drum-centred with the lab's axes (gravity along −y): the steady surface is
// steady in this frame; a frame turning with the drum would see it rotate.
#include <optional>
#include <vector>

#include "granflow/analysis/profile.hpp"
#include "granflow/core/frame.hpp"

namespace granflow {

/// Highest particle top in each x bin over [−radius, radius), occupied bins only (an empty bin
/// is outside the material, not a zero height). `ranks` combines the frame's parts on the
/// processes of a distributed run.
Profile drum_surface(const ParticleFrame& frame, double bin_width, double radius,
                     const RankReduction& ranks = whole_system());

struct LineFit {
  double slope = 0.0;
  double intercept = 0.0;
  int points = 0;
};
/// Least-squares line y = slope·x + intercept; points = 0 (and NaN slope) for fewer than 2
/// points or all x equal.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

/// The line fitted to the middle `fit_fraction` of the surface's x extent.
LineFit fit_surface_middle(const Profile& surface, double fit_fraction);

/// Dynamic angle of repose in degrees: atan of the fitted slope, signed positive when the
/// surface rises toward the side where the wall carries material up (x > 0 for ω > 0,
/// x < 0 for ω < 0; ω = 0 counts as ω > 0). NaN when the fit has fewer than 2 points.
double dynamic_angle_deg(const Profile& surface, double angular_velocity, double fit_fraction);

/// Area of material per unit depth: Σ over the surface's bins of (S − y_wall)·width, with
/// y_wall(x) = −√(R² − x²) the drum's bottom; heights are clamped at ≥ 0.
double drum_area(const Profile& surface, double radius, double bin_width);

/// Dynamic equilibrium: the earliest t_k, with at least two windows of data after it, such that
/// every fully observed window [t_j, t_j + window] with t_j >= t_k (>= 3 samples; mean m_j,
/// variance s_j², n_j samples) has |m_j − M_k| <= tolerance + 2 σ/√n_j, M_k the mean of all v
/// from t_k on, and s_j² <= 3 σ² + tolerance². σ² is the steady noise: the median s_j² over
/// the windows in the second half of the series. So noise is not mistaken for drift, a drift
/// larger than `tolerance` is rejected, and so is an oscillation a window mean would average
/// away. Nothing if no such time exists.
std::optional<double> equilibrium_time(const std::vector<double>& t, const std::vector<double>& v,
                                       double window, double tolerance);

}  // namespace granflow

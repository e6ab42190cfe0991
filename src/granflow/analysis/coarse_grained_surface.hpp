#pragma once
// The free surface of a deposit from its coarse-grained solid volume fraction (PHYSICS.md §4),
// one definition for DEM grains and SPH particles: each particle's solid area is spread by a
// Gaussian of width w (Weinhart, Thornton, Luding & Bokhove 2012, Granular Matter 14:289), and
// the surface is where the field falls to half its bulk value. Formulas: docs/measures.md.
#include <cstddef>
#include <vector>

#include "granflow/analysis/profile.hpp"
#include "granflow/core/frame.hpp"
#include "granflow/core/rank_reduction.hpp"

namespace granflow {

struct CoarseGrainingSettings {
  double width = 0.005;       // w (m): the Gaussian's standard deviation, cut off at 3w
  double x_min = 0.0;         // the back wall: the field is mirrored there
  double x_max = 0.6;         // the floor's end
  double floor_y = 0.0;       // the floor: the field is mirrored there
  double node_spacing = 0.0;  // grid step (m); 0: w / 4
};

/// φ(x, y) sampled on a regular grid: nodes x_i = x0 + i·dx (i < nx), y_j = y0 + j·dy (j < ny).
struct VolumeFractionField {
  double x0 = 0.0, y0 = 0.0, dx = 0.0, dy = 0.0;
  std::size_t nx = 0, ny = 0;
  std::vector<double> phi;  // phi[i * ny + j]
  double at(std::size_t i, std::size_t j) const { return phi[i * ny + j]; }
  double x(std::size_t i) const { return x0 + static_cast<double>(i) * dx; }
  double y(std::size_t j) const { return y0 + static_cast<double>(j) * dy; }
};

/// φ(r) = Σ_p V_p W(r − r_p) at the grid's nodes, W(u, v) = g(u) g(v), g the 1D Gaussian of
/// standard deviation w cut at |u| = 3w and renormalised, with the particles' mirror images in
/// the back wall and the floor (so no solid is lost through them). V_p: `frame.volumes` where
/// given (SPH: m/ρ), else the disk π R² (2D) or the sphere (4/3)π R³ over the frame's z depth
/// (3D). The grid spans [x_min, x_max] and the floor up to the highest particle + 3w.
/// `ranks` combines the frame's parts on the processes of a distributed run (the grid's sums,
/// the highest particle, the depth). Throws InputError for w <= 0 or x_max <= x_min.
VolumeFractionField volume_fraction(const ParticleFrame& frame, const CoarseGrainingSettings& s,
                                    const RankReduction& ranks = whole_system());

/// The bulk value φ_b: the median of φ over the deposit's interior, the nodes at least 3w below
/// a provisional surface (where φ falls to half its maximum) everywhere within 3w in x, i.e.
/// nodes whose kernel reaches no free surface; the nodes above half the maximum if there are
/// none. 0 for an empty field.
double bulk_volume_fraction(const VolumeFractionField& f, double width);

struct CoarseGrainedSurface {
  Profile surface;             // S at every grid column x_i; 0 where φ < φ_b / 2 throughout
  double bulk_fraction = 0.0;  // φ_b
  double node_spacing = 0.0;
};

/// S(x_i): the highest y where φ(x_i, y) = φ_b / 2, walking down from the top of the grid and
/// interpolating linearly between the two nodes around the crossing; the floor (0 height) if
/// φ < φ_b / 2 all the way down.
CoarseGrainedSurface coarse_grained_surface(const ParticleFrame& frame,
                                            const CoarseGrainingSettings& s,
                                            const RankReduction& ranks = whole_system());

}  // namespace granflow

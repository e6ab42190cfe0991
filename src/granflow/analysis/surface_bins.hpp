#pragma once
// The per-bin maxima behind the free surface (PHYSICS.md §4), with the bin occupancy that the
// drum needs (an empty bin there is outside the material, not a zero height).
#include <cstddef>
#include <vector>

#include "granflow/core/frame.hpp"
#include "granflow/core/rank_reduction.hpp"

namespace granflow {

struct SurfaceBins {
  double x_min = 0.0;
  double x_max = 0.0;
  double width = 0.0;
  std::vector<double> top;  // highest y + extent of the particles in the bin
  std::vector<int> count;   // particles in the bin
  std::size_t size() const { return top.size(); }
  /// Centre of bin i (the last bin may be partial: its centre is that of the part in range).
  double centre(std::size_t i) const;
};

/// Bins [x_min, x_max) into ceil((x_max − x_min)/width) bins (the last one possibly partial).
/// A particle is in the bin of its centre's x and in every bin whose centre x_b it covers,
/// |x_b − x| <= half-width (PHYSICS.md §4 "in the bin", made robust to bins narrower than
/// grains); its top is y + extent. The half-width is `frame.half_widths` where given, else the
/// extent.
/// `ranks` combines the bins of the frame's parts on the processes of a distributed run.
/// Throws InputError for width <= 0 or x_max <= x_min.
SurfaceBins surface_bins(const ParticleFrame& frame, double width, double x_min, double x_max,
                         const RankReduction& ranks = whole_system());

}  // namespace granflow

#include "granflow/dem/static_overlap.hpp"

#include <cmath>

namespace granflow::dem {

StaticOverlap estimate_static_overlap(const StaticOverlapInputs& in) {
  StaticOverlap s;
  const double stress = in.packing_fraction * in.solid_density * in.gravity * in.depth;
  // The load on one bottom grain: the vertical stress over its cross-section (a rod's
  // diameter × length in 2D, d² in 3D).
  const double area = in.dimension == 2 ? in.diameter * in.rod_length : in.diameter * in.diameter;
  s.mean_force = stress * area;
  s.peak_force = kPeakForceRatio * s.mean_force;
  if (in.linear_stiffness > 0.0) {
    s.overlap = s.peak_force / in.linear_stiffness;
  } else {
    const double r = 0.5 * in.diameter;
    s.overlap = std::pow(3.0 * s.peak_force / (4.0 * in.e_star * std::sqrt(r)), 2.0 / 3.0);
  }
  s.ratio = s.overlap / in.diameter;
  return s;
}

}  // namespace granflow::dem

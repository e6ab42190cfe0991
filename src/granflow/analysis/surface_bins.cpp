#include "granflow/analysis/surface_bins.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "granflow/core/error.hpp"

namespace granflow {

double SurfaceBins::centre(std::size_t i) const {
  const double lo = x_min + static_cast<double>(i) * width;
  const double hi = std::min(lo + width, x_max);
  return 0.5 * (lo + hi);
}

SurfaceBins surface_bins(const ParticleFrame& frame, double width, double x_min, double x_max,
                         const RankReduction& ranks) {
  if (!(width > 0.0) || !std::isfinite(width))
    throw InputError("analysis.bin_width = " + std::to_string(width) +
                     ": the free-surface bin width must be a positive length in m");
  if (!(x_max > x_min))
    throw InputError("free surface range [" + std::to_string(x_min) + ", " + std::to_string(x_max) +
                     ") is empty: x_max must exceed x_min");
  SurfaceBins b;
  b.x_min = x_min;
  b.x_max = x_max;
  b.width = width;
  // A relative slack so that a range that is a whole number of bins gets no sliver bin.
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil((x_max - x_min) / width - 1e-9)));
  b.top.assign(n, -std::numeric_limits<double>::infinity());
  b.count.assign(n, 0);
  // A particle belongs to its centre's bin and to every bin whose centre lies under it
  // (|x_bin − x| <= extent): with bins narrower than the largest particles no bin inside the
  // material is left empty, and the toe is the last particle's edge, not its centre.
  const auto last = static_cast<double>(n - 1);
  for (std::size_t p = 0; p < frame.size(); ++p) {
    const double x = frame.positions[p][0];
    const double top_e = p < frame.extents.size() ? std::max(0.0, frame.extents[p]) : 0.0;
    // The x cover is the particle's half-width, which on an SPH lattice (Δx/2) differs from the
    // extent above its centre (Δy/2): a cover of Δy/2 would leave bins between columns empty.
    const double e = p < frame.half_widths.size() ? std::max(0.0, frame.half_widths[p]) : top_e;
    if (!std::isfinite(x) || x + e < x_min || x - e >= x_max) continue;
    const double top = frame.positions[p][1] + top_e;
    double lo = std::ceil((x - e - x_min) / width - 0.5);
    double hi = std::floor((x + e - x_min) / width - 0.5);
    if (x >= x_min && x < x_max) {  // its own bin, even when narrower than the bin spacing
      const double own = std::min(last, std::floor((x - x_min) / width));
      lo = std::min(lo, own);
      hi = std::max(hi, own);
    }
    lo = std::max(lo, 0.0);
    hi = std::min(hi, last);
    for (auto i = static_cast<std::ptrdiff_t>(lo); i <= static_cast<std::ptrdiff_t>(hi); ++i) {
      const auto k = static_cast<std::size_t>(i);
      b.top[k] = std::max(b.top[k], top);
      ++b.count[k];
    }
  }
  ranks.max(b.top);
  ranks.sum(b.count);
  return b;
}

}  // namespace granflow

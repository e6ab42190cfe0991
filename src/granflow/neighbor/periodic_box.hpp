#pragma once
// Periodic boundaries along any subset of the axes: the box [lo, hi) on each periodic axis,
// positions wrapped back into it and pair vectors taken as the minimum image. Valid while the
// periodic length is at least twice the interaction cut-off, so that at most one image of a
// particle is ever within reach (checked by the users of the box).
#include <array>
#include <cmath>

#include "granflow/core/vec.hpp"

namespace granflow {

template <int D>
struct PeriodicBox {
  std::array<bool, D> periodic{};
  Vec<D> lo{}, hi{};

  bool any() const {
    for (int k = 0; k < D; ++k)
      if (periodic[k]) return true;
    return false;
  }
  double length(int k) const { return hi[k] - lo[k]; }
  /// Makes axis k periodic over [lo, hi).
  void set(int k, double lo_k, double hi_k) {
    periodic[k] = true;
    lo[k] = lo_k;
    hi[k] = hi_k;
  }

  /// Minimum image of a pair vector whose ends are both inside the box (|d_k| < L_k). The
  /// conditional form is exactly antisymmetric: image(−d) = −image(d) bit for bit.
  void minimum_image(Vec<D>& d) const {
    for (int k = 0; k < D; ++k) {
      if (!periodic[k]) continue;
      const double l = hi[k] - lo[k];
      if (d[k] > 0.5 * l)
        d[k] -= l;
      else if (d[k] < -0.5 * l)
        d[k] += l;
    }
  }

  /// Wraps a position back into [lo, hi) on the periodic axes (any distance away).
  void wrap(Vec<D>& x) const {
    for (int k = 0; k < D; ++k) {
      if (!periodic[k]) continue;
      const double l = hi[k] - lo[k];
      if (x[k] >= hi[k] || x[k] < lo[k]) {
        x[k] -= l * std::floor((x[k] - lo[k]) / l);
        if (x[k] >= hi[k]) x[k] = lo[k];  // round-off just below lo came back as hi
      }
    }
  }

  /// One drift x + v Δt with the wrap folded in: a particle leaving through a face is shifted
  /// by L before the displacement is added, so that the rounding of the new position is that
  /// of a position inside the box (no extra bits are lost at a crossing where x − L is exact).
  void drift(Vec<D>& x, const Vec<D>& dx) const {
    for (int k = 0; k < D; ++k) {
      const double xn = x[k] + dx[k];
      if (!periodic[k]) {
        x[k] = xn;
        continue;
      }
      const double l = hi[k] - lo[k];
      if (xn >= hi[k])
        x[k] = (x[k] - l) + dx[k];
      else if (xn < lo[k])
        x[k] = (x[k] + l) + dx[k];
      else
        x[k] = xn;
      if (x[k] >= hi[k] || x[k] < lo[k]) {  // moved by more than L, or round-off at a face
        Vec<D> y = x;
        wrap(y);
        x[k] = y[k];
      }
    }
  }
};

}  // namespace granflow

#pragma once
// What the contact solve of a pair of shaped grains keeps between steps to start from (its warm
// start; docs/dem.md "Shaped grains"), and the start it gives.
//
// A solve ends at z = (X − x̄, s[, k]): the midway point X minus the centres' midpoint x̄, λ as
// s = (λ − 1/λ)/2 (lambda_code in exit_solve.hpp), and in 2D the gauges' value k there. The
// next step's solve starts from z plus z's change over the last step, the linear extrapolation
// of the pair's smooth motion: its error is of second order in the time step, where z alone
// leaves one of first order, and Newton then needs about half the evaluations.
#include <array>
#include <cmath>

namespace granflow::dem {

/// z in [0, 4) ((x, y, s, k) in 2D, (x, y, z, s) in 3D) and its change over the last solve in
/// [4, 8). Symmetric in the two grains but for the sign of s (and of its change); all of z
/// zero: none.
using WarmStart = std::array<double, 8>;

/// Whether w holds a solve (a zero z: none).
inline bool has_warm_start(const WarmStart& w) {
  return w[0] != 0.0 || w[1] != 0.0 || w[2] != 0.0 || w[3] != 0.0;
}

/// Where a solve starts from the warm start w: z plus its last change, or z itself where the
/// midway point moved by more than a tenth of `scale` (the smaller grain's size) in the last
/// step: a jump (nearly flat faces meeting, where X slides far for a small turn), beyond which
/// the extrapolation misleads.
template <int D>
std::array<double, 4> warm_start_point(const WarmStart& w, double scale) {
  double moved = 0.0;
  for (int k = 0; k < D; ++k) moved += w[4 + k] * w[4 + k];
  const bool extrapolate = moved <= 0.01 * scale * scale;
  std::array<double, 4> z{};
  for (int k = 0; k < 4; ++k) z[k] = extrapolate ? w[k] + w[4 + k] : w[k];
  return z;
}

/// The warm start after a solve that ended at z, started from `before` (its change: none when
/// `before` held no solve).
inline WarmStart next_warm_start(const std::array<double, 4>& z, const WarmStart& before) {
  const bool had = has_warm_start(before);
  WarmStart w{};
  for (int k = 0; k < 4; ++k) {
    w[k] = z[k];
    w[4 + k] = had ? z[k] - before[k] : 0.0;
  }
  return w;
}

/// The warm start of a pair seen from its other grain: the same point, s and its change negated
/// (λ → 1/λ).
template <int D>
inline WarmStart warm_start_from_partner(WarmStart w) {
  w[D] = -w[D];
  w[4 + D] = -w[4 + D];
  return w;
}

}  // namespace granflow::dem

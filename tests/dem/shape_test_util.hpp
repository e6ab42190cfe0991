#pragma once
// Helpers for the shaped-grain tests: random orientations and short numbers in messages.
#include <cstdio>
#include <random>
#include <string>

#include "granflow/dem/shape/quaternion.hpp"

namespace granflow::dem::test {

/// x with three significant digits, for failure messages.
inline std::string scientific(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

/// A rotation uniform over SO(3): a normalised quaternion of four normal deviates.
inline Quaternion random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Quaternion{n(rng), n(rng), n(rng), n(rng)}.normalized();
}

}  // namespace granflow::dem::test

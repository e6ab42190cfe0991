// The overlap a bed at rest needs (docs/dem.md Grain stiffness), against a hand computation of
// Hertz's δ = (3F/(4E*√R))^{2/3} and the linear δ = F/k_n.
#include <gtest/gtest.h>

#include <cmath>

#include "granflow/dem/static_overlap.hpp"

using namespace granflow::dem;

TEST(StaticOverlap, HertzOfThePaperColumn) {
  StaticOverlapInputs in;
  in.dimension = 2;
  in.depth = 0.1;
  in.solid_density = 2700.0;
  in.packing_fraction = 0.84;
  in.diameter = 0.0016;
  in.rod_length = 0.05;
  in.e_star = 5.84e6 / (2.0 * (1.0 - 0.09));
  const StaticOverlap o = estimate_static_overlap(in);
  // F = 0.84 · 2700 · 9.81 · 0.1 · 0.0016 · 0.05 = 0.177993 N; peak 3F = 0.533978 N;
  // δ = (3 · 0.53401 / (4 · 3.2088e6 · √0.0008))^{2/3} = 2.690e-4 m = 16.8 % of d.
  EXPECT_NEAR(o.mean_force, 0.177993, 1e-6);
  EXPECT_NEAR(o.peak_force, 3.0 * o.mean_force, 1e-12);
  EXPECT_NEAR(o.overlap, 2.6903e-4, 1e-7);
  EXPECT_NEAR(o.ratio, o.overlap / 0.0016, 1e-12);
  // Four times deeper: four times the force, 4^{2/3} the overlap.
  in.depth = 0.4;
  EXPECT_NEAR(estimate_static_overlap(in).overlap / o.overlap, std::pow(4.0, 2.0 / 3.0), 1e-12);
}

TEST(StaticOverlap, LinearSpringAndSpheres) {
  StaticOverlapInputs in;
  in.dimension = 3;
  in.depth = 0.05;
  in.solid_density = 2500.0;
  in.packing_fraction = 0.64;
  in.diameter = 0.002;
  in.linear_stiffness = 1e4;
  const StaticOverlap o = estimate_static_overlap(in);
  const double f = 0.64 * 2500.0 * 9.81 * 0.05 * 0.002 * 0.002;  // the stress on d²
  EXPECT_NEAR(o.mean_force, f, 1e-15);
  EXPECT_NEAR(o.overlap, 3.0 * f / 1e4, 1e-15);
}

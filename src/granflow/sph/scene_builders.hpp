#pragma once
// Scenes of the paper's two cases for the SPH solver (PHYSICS.md §3 conventions): a column of
// material particles with geostatic stress between boundary-particle walls, and a partly
// filled drum with a rotating wall of particle rings.
#include "granflow/sph/sph_scene.hpp"

namespace granflow::sph {

struct ColumnSceneSpec {
  double width = 0.2, height = 0.1, floor_length = 0.6;
  int particles_across_width = 51;
  int boundary_layers = 3;
  bool with_gate = true;  // boundary particles of the gate at x = width
  double density = 2080.0;
  double gravity = 9.81;  // magnitude, acting along −y
  double k0 = 0.5;        // σ_xx = σ_zz = K0 σ_yy
};

/// Δx = width/particles_across_width; ny = round(height/Δx) rows (ties up), Δy = height/ny,
/// so the column's area is exactly width × height. Geostatic σ_yy = −ρ g (H − y) (PHYSICS.md §2
/// Initial stress).
SphScene build_column_scene(const ColumnSceneSpec& spec);

struct DrumSceneSpec {
  double radius = 0.125;
  double fill_fraction = 0.2;
  double spacing = 0.002;
  int boundary_layers = 3;
  double density = 2080.0;
  double gravity = 9.81;
  double k0 = 0.5;
};

/// Lattice points inside r ≤ R − Δx/2 below the fill level y_f (the chord whose segment has
/// fill_fraction × πR²); geostatic stress below y_f; wall rings at R + (k + ½)Δx.
SphScene build_drum_scene(const DrumSceneSpec& spec);

/// Height of the chord that cuts `fraction` of a circle of radius r (centre at the origin).
double drum_fill_level(double radius, double fraction);

}  // namespace granflow::sph

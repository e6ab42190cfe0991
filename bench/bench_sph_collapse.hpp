#pragma once
// The SPH column collapse both SPH benchmarks run: the paper's 0.2 × 0.1 m column on a 0.6 m
// floor, gate removed at t = 0, ψ = 5° with the matched potential (the paper's α_ψ = 3 sin ψ
// blows up at ψ = 5°: docs/sph.md, Known problems).
#include <numbers>

#include "granflow/sph/scene_builders.hpp"
#include "granflow/sph/sph_solver.hpp"

namespace granflow::bench {

inline sph::SphSolver make_sph_collapse(int across, int threads) {
  using namespace sph;
  ColumnSceneSpec spec;
  spec.particles_across_width = across;
  spec.with_gate = false;
  spec.density = 2080.0;
  spec.k0 = 0.3 / 0.7;
  const double deg = std::numbers::pi / 180.0;
  SphParams p;
  p.density = 2080.0;
  p.youngs_modulus = 5.84e6;
  p.material = make_drucker_prager(5.84e6, 0.3, 21.9 * deg, 5.0 * deg, 0.0, false,
                                   DilatancyPotential::matched);
  p.threads = threads;
  return SphSolver(build_column_scene(spec), p);
}

}  // namespace granflow::bench

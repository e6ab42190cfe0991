#pragma once
// The SPH column collapse the SPH benchmarks run: the shipped case
// (cases/column_collapse_sph.toml, its defaults: the paper's 0.2 × 0.1 m column on a 0.6 m
// floor, ψ = 5°, the gate lifted as the case lifts it) at `across` particles across the width.
#include <omp.h>

#include <memory>
#include <string>

#include "granflow/cases/sph_case.hpp"
#include "granflow/run/case_loader.hpp"

namespace granflow::bench {

/// The simulation (keep it alive) and, through sph_solver_of, the solver to step.
inline std::unique_ptr<Simulation> make_sph_collapse(int across, int threads) {
  omp_set_num_threads(threads);
  const Config cfg = load_case(std::string(GRANFLOW_SOURCE_DIR) + "/cases/column_collapse_sph.toml",
                               {"sph.particles_across_width=" + std::to_string(across)});
  return make_sph_simulation(cfg);
}

}  // namespace granflow::bench

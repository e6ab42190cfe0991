#pragma once
// Builds an SPH simulation of one of the paper's cases from a validated Config.
#include <memory>

#include "granflow/config/config.hpp"
#include "granflow/core/simulation.hpp"
#include "granflow/sph/sph_solver.hpp"

namespace granflow {

/// The [sph] keys.
ParameterTable sph_parameters();

/// Builds the SPH scene (boundary particles, material particles with their initial stress).
/// Throws InputError for inconsistent settings.
std::unique_ptr<Simulation> make_sph_simulation(const Config& cfg);

/// The solver an SPH simulation of make_sph_simulation steps (benchmarks step it directly).
/// Throws std::invalid_argument for another method's simulation.
sph::SphSolver& sph_solver_of(Simulation& sim);

}  // namespace granflow

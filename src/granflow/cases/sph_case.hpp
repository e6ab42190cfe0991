#pragma once
// Builds an SPH simulation of one of the paper's cases from a validated Config.
#include <memory>

#include "granflow/config/config.hpp"
#include "granflow/core/simulation.hpp"

namespace granflow {

/// The [sph] keys.
ParameterTable sph_parameters();

/// Builds the SPH scene (boundary particles, material particles with their initial stress).
/// Throws InputError for inconsistent settings.
std::unique_ptr<Simulation> make_sph_simulation(const Config& cfg);

}  // namespace granflow

#pragma once
// Mappings from a restitution coefficient e to the damping parameter β of PHYSICS.md §1
// (γ_n = −2√(5/6) β √(S_n m*); β < 0 for e < 1).
#include <string>

namespace granflow::dem {

/// LIGGGHTS' linear-spring mapping β = ln e / √(ln²e + π²) (PHYSICS.md §1). With Hertz
/// stiffness it rebounds with a slightly smaller e (≈ 0.11 for 0.12).
double beta_liggghts(double e);

/// The β that makes a Hertz collision with the force clamped at zero rebound with exactly e.
/// Solved once by bisection on the dimensionless single-contact ODE (see restitution.cpp).
double beta_hertz_exact(double e);

/// The rebound restitution of a Hertz contact with damping β and the force clamped at zero:
/// integrates x'' = −(x^{3/2} + √5 |β| x^{1/4} x') from x = 0, x' = 1 (RK4).
double hertz_restitution_of_beta(double beta);

/// "liggghts" or "exact" → β for e (throws std::invalid_argument for another name).
double beta_from_restitution(double e, const std::string& mapping);

}  // namespace granflow::dem

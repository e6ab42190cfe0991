#pragma once
// What a case sets for the contacts of a pair of materials (or a material and the walls); each
// law makes its precomputed parameters from it (make_params).

namespace granflow::dem {

struct ContactSettings {
  double friction = 0.0;           // μ_s
  double rolling_friction = 0.0;   // μ_r
  double rolling_damping = 0.3;    // η_r
  double beta = 0.0;               // damping parameter from e (restitution.hpp), <= 0
  double linear_stiffness = 0.0;   // k_n for the linear law, N/m
  bool clamp_normal_force = true;  // F_n >= 0 (PHYSICS.md §1); false: attraction allowed
};

}  // namespace granflow::dem

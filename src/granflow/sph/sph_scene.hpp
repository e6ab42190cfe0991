#pragma once
// The input of an SPH run: material particles with their initial state, boundary particles,
// the walls for output and the domain box. Built by the cases, read once by SphSolver.
#include <cstdint>
#include <vector>

#include "granflow/core/vec.hpp"
#include "granflow/sph/drucker_prager.hpp"

namespace granflow::sph {

/// How a boundary particle moves (PHYSICS.md §2 Boundaries).
enum class BoundaryMotion : std::uint8_t {
  fixed = 0,     // floor, back wall, end wall
  gate = 1,      // fixed until the gate removal time, then gone
  rotating = 2,  // drum wall: rotates about the origin with Ω(t)
};

struct SphScene {
  double spacing_x = 0.0;  // lattice spacing Δx of the material (particle volume Δx Δy)
  double spacing_y = 0.0;  // Δy (equal to Δx unless the height is not a multiple of Δx)

  // Material particles.
  std::vector<Vec2> position;
  std::vector<Vec2> velocity;
  std::vector<PlaneStress> stress;
  std::vector<std::uint8_t> clamped;  // 1: held at rest (the clamp of the plate test); may be empty

  // Boundary particles (reference positions at t = 0, inward wall normals).
  std::vector<Vec2> boundary_position;
  std::vector<Vec2> boundary_normal;
  std::vector<BoundaryMotion> boundary_motion;

  // Walls for output, as polylines at t = 0 (rotating ones rotate with the drum), with motion.
  std::vector<std::vector<Vec2>> wall_lines;
  std::vector<BoundaryMotion> wall_motion;

  // A material particle outside this box has left the domain (health check).
  Vec2 domain_lo{{-1e30, -1e30}};
  Vec2 domain_hi{{1e30, 1e30}};
};

}  // namespace granflow::sph

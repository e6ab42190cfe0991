#include "granflow/config/common_parameters.hpp"

#include <limits>

namespace granflow {

ParameterTable common_parameters() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  return {
      string_param("case.type", "column_collapse", {"column_collapse", "drum"},
                   "Which of the paper's cases to build (PHYSICS.md §3)"),
      string_param("case.method", "dem", {"dem", "sph"}, "Discrete elements or SPH continuum"),
      int_param("case.dimension", 2, 2, 3, "2: disks / plane strain; 3: spheres (DEM only)"),
      real_param("case.end_time", 1.0, "s", 0, 1e4, "Physical time simulated", true),
      int_param("case.seed", 1, 0, 2147483647, "Seed of the random number generator (packing)"),

      real_param("column.width", 0.20, "m", 0, inf, "Initial column width (x)", true),
      real_param("column.height", 0.10, "m", 0, inf, "Initial column height (y)", true),
      real_param("column.floor_length", 0.60, "m", 0, inf,
                 "Length of the floor from the back wall at x = 0", true),
      real_param("column.gate_removal_time", 0.0, "s", 0, inf,
                 "Time at which the gate at x = column.width is removed"),

      real_param("drum.radius", 0.125, "m", 0, inf, "Inner radius of the drum", true),
      real_param("drum.angular_velocity", 6.283185307179586, "rad/s", -1e3, 1e3,
                 "Rotation rate about z; positive is counter-clockwise"),
      real_param("drum.fill_fraction", 0.2, "-", 0, 1, "Fraction of the drum's area filled", true,
                 true),
      real_param("drum.spin_up_time", 0.0, "s", 0, inf,
                 "Time over which the drum accelerates linearly to its angular velocity"),

      real_param("material.solid_density", 2700, "kg/m^3", 0, inf,
                 "Density of the grains (DEM particles; aluminium rods)", true),
      real_param("material.bulk_density", 2080, "kg/m^3", 0, inf,
                 "Bulk density of the packed material (SPH continuum; 20.4 kN/m^3 / g)", true),
      real_param("material.youngs_modulus", 5.84e6, "Pa", 0, inf, "Young's modulus E", true),
      real_param("material.poisson_ratio", 0.3, "-", -1, 0.5, "Poisson ratio ν", true, true),
      real_param("material.friction_angle", 21.9, "deg", 0, 90, "Internal friction angle φ (SPH)",
                 false, true),
      real_param("material.dilatancy_angle", 5.0, "deg", 0, 90, "Dilatancy angle ψ (SPH)", false,
                 true),
      real_param("material.cohesion", 0.0, "Pa", 0, inf, "Cohesion c (SPH)"),

      real_param("output.interval", 0.05, "s", 0, inf,
                 "Physical time between output frames and measures", true),
      bool_param("output.frames", true, "Write VTK frames (.vtp + .pvd) at every output time"),
      bool_param("output.pieces", false,
                 "DEM on several MPI ranks: each rank writes its own particles of a frame "
                 "(frames/particles_NNNNNN/piece_R.vtp) and rank 0 frames/particles_NNNNNN.pvtp, "
                 "which lists them and which particles.pvd names; the measures then combine the "
                 "ranks' pieces by reductions and no rank gathers the frame "
                 "(docs/parallel.md Output). Elsewhere the one .vtp"),
      real_param("output.checkpoint_interval", 0.0, "s", 0, inf,
                 "Physical time between checkpoints (0: at every output time), also written at the "
                 "end and on interruption"),
      real_param("output.progress_interval", 2.0, "s", 0, inf,
                 "Wall time between progress lines when output is not a terminal", true),

      real_param("analysis.surface_threshold", 0.002, "m", 0, inf,
                 "Deposit height below which the run-out toe is placed (PHYSICS.md §4)"),
      string_param("analysis.surface", "coarse_grained", {"coarse_grained", "bins"},
                   "Column free surface: where the coarse-grained solid fraction falls to half "
                   "its bulk value, or the highest particle top per bin (docs/measures.md); the "
                   "drum uses bins"),
      real_param("analysis.coarse_graining_width", 0.005, "m", 0, inf,
                 "Width w of the coarse-graining Gaussian (standard deviation, cut at 3w): about "
                 "two diameters of the paper's 1.6/3.0 mm rods",
                 true),
      real_param("analysis.bin_width", 0.0, "m", 0, inf,
                 "Bin width of the bin-top surface (0: the smallest particle diameter or Δx)"),
      string_param("analysis.reference_profile", "", {},
                   "CSV of (x, y) points of a reference free surface for the discrepancy"),
  };
}

}  // namespace granflow

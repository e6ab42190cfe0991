#pragma once
// The largest overlap a bed at rest needs to carry its own weight (PHYSICS.md §1 Normal force),
// estimated before a run so that grains too soft for the case are caught at `granflow check`.
namespace granflow::dem {

struct StaticOverlapInputs {
  int dimension = 2;
  double depth = 0.0;             // height of material above the bottom grains [m]
  double solid_density = 0.0;     // ρ_s [kg/m³]
  double packing_fraction = 0.0;  // φ of the bed
  double diameter = 0.0;          // the smallest grain [m]
  double rod_length = 0.0;        // 2D: disks are rods of this length [m]
  double e_star = 0.0;            // E* of a grain on the floor [Pa]
  double linear_stiffness = 0.0;  // > 0: the linear law's k_n [N/m] instead of Hertz
  double gravity = 9.81;
};

struct StaticOverlap {
  double mean_force = 0.0;  // the weight per bottom grain: φ ρ_s g depth × its cross-section
  double peak_force = 0.0;  // kPeakForceRatio × mean_force
  double overlap = 0.0;     // δ at the peak force [m]
  double ratio = 0.0;       // δ / diameter
};

/// Contact forces in a granular bed have an exponential tail, P(f) ∝ exp(−β f/⟨f⟩) with
/// β ≈ 1.5 (Radjai et al. 1996, Phys. Rev. Lett. 77:274; Mueth, Jaeger & Nagel 1998, Phys.
/// Rev. E 57:3164), so the largest of the ~10²–10³ bottom contacts is ≈ ln(N)/β ≈ 3 ⟨f⟩.
inline constexpr double kPeakForceRatio = 3.0;

/// Hertz δ = (3F / (4E*√R))^{2/3} (R* = R on a wall) or linear δ = F/k_n at the peak force.
StaticOverlap estimate_static_overlap(const StaticOverlapInputs& in);

}  // namespace granflow::dem

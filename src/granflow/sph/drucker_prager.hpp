#pragma once
// Elastic–perfectly plastic, non-associated Drucker–Prager model in plane strain, as pure
// functions of the stress state (PHYSICS.md §2 Constitutive model). Tension positive.

namespace granflow::sph {

/// Plane-strain stress: xx, yy, xy in the plane and zz out of it (ε̇_zz = 0).
struct PlaneStress {
  double xx = 0.0, yy = 0.0, zz = 0.0, xy = 0.0;
};

/// L^{αβ} = ∂v^α/∂x^β in the plane (the out-of-plane components are zero).
struct VelocityGradient {
  double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
};

/// Material constants with the derived Drucker–Prager constants precomputed once.
struct DruckerPrager {
  double bulk_modulus = 0.0;   // K = E/(3(1−2ν))
  double shear_modulus = 0.0;  // G = E/(2(1+ν))
  double alpha_phi = 0.0;      // tan φ/√(9 + 12 tan²φ)
  double k_c = 0.0;            // 3c/√(9 + 12 tan²φ)
  double alpha_psi = 0.0;      // α_ψ of the potential g = √J2 + α_ψ I1 (paper: 3 sin ψ)
  bool elastic_only = false;   // no yield surface (elastic verification cases)
};

/// The I1 coefficient α_ψ of the plastic potential g = √J2 + α_ψ I1.
enum class DilatancyPotential {
  paper,  // α_ψ = 3 sin ψ (PHYSICS.md §2, the paper's g = √J2 + 3 I1 sin ψ)
  matched,  // α_ψ = tan ψ/√(9 + 12 tan²ψ), the plane-strain match used for α_φ (Bui 2008 form)
};

/// Builds the model from E [Pa], ν, φ and ψ [rad] and c [Pa].
DruckerPrager make_drucker_prager(double youngs_modulus, double poisson_ratio,
                                  double friction_angle, double dilatancy_angle, double cohesion,
                                  bool elastic_only = false,
                                  DilatancyPotential potential = DilatancyPotential::paper);

struct Invariants {
  double i1 = 0.0;  // tr σ (with σ_zz)
  double j2 = 0.0;  // ½ s:s
  PlaneStress s;    // deviator
};
Invariants invariants(const PlaneStress& s);

/// f = √J2 + α_φ I1 − k_c (≤ 0 admissible).
double yield_function(const DruckerPrager& m, const PlaneStress& s);

struct StressRateResult {
  PlaneStress rate;                  // dσ/dt
  double lambda_dot = 0.0;           // plastic multiplier rate λ̇ (0 while elastic)
  double plastic_strain_rate = 0.0;  // equivalent deviatoric plastic strain rate λ̇/√3
};

/// dσ/dt = Jaumann rotation + 2G ė + K ε̇_v δ − λ̇ [3K α_ψ δ + (G/√J2) s], with λ̇ from the
/// consistency condition, denominator 9 α_φ α_ψ K + G (PHYSICS.md §2: with α_ψ = 3 sin ψ these
/// are 9K sin ψ and 27 α_φ K sin ψ + G).
StressRateResult stress_rate(const DruckerPrager& m, const PlaneStress& s,
                             const VelocityGradient& l);

struct ReturnResult {
  bool cracked = false;         // tension cracking shifted the normal stresses
  bool scaled = false;          // the deviator was scaled back to the yield surface
  double plastic_strain = 0.0;  // equivalent deviatoric plastic strain of the scaling
  double opening = 0.0;  // volumetric strain ΔI1/(3K) released by the cracking (crack opening)
};

/// Bui (2008) stress return (PHYSICS.md §2): (1) tension cracking if −α_φ I1 + k_c < 0,
/// (2) deviator scaling by r = (−α_φ I1 + k_c)/√J2 if −α_φ I1 + k_c < √J2. Leaves the stress on
/// or inside the yield surface.
ReturnResult return_to_yield(const DruckerPrager& m, PlaneStress& s);

/// Crack closure (docs/sph.md): a compressive in-plane areal rate ε̇_xx + ε̇_yy < 0 first closes
/// the open-crack strain `opening` (stress-free) over dt; l is reduced isotropically in the plane
/// by the closed part (ε_zz = 0). Returns the strain closed (0 ≤ closed ≤ opening).
double close_cracks(VelocityGradient& l, double opening, double dt);

/// Dilatancy cut-off (docs/sph.md): the factor on α_ψ, max(0, 1 − dilation/max_dilation) for a
/// dilation ρ0/ρ − 1 > 0, 1 otherwise or when max_dilation ≤ 0 (constant ψ).
double dilatancy_scale(double dilation, double max_dilation);

}  // namespace granflow::sph

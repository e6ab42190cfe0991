#pragma once
// The rotation of a rigid grain with principal moments I = (I1, I2, I3) about its body axes,
// written for velocity Verlet: the state is the orientation q (body → world) and the angular
// momentum L in the world frame, and a step is
//   rotation_half_kick(L, torque(t), dt);  free_rotation_step(q, L, I, dt);
//   (forces at t + dt)  rotation_half_kick(L, torque(t + dt), dt);
// The free rotation is the symmetric splitting of the free-body Hamiltonian
// H = Σ_k L_k²/(2 I_k) (L_k the body components) into its three terms (Dullweber, Leimkuhler &
// McLachlan 1997, J. Chem. Phys. 107:5840; the NO_SQUISH sequence of Miller et al. 2002, J. Chem.
// Phys. 116:8649): exact flows about body axes 3, 2, 1, 2, 3 for dt/2, dt/2, dt, dt/2, dt/2.
// Each flow turns the body about its axis k by L_k dt/I_k with the world L fixed (H_k does not
// change under world rotations), so L is conserved exactly, |L| with it, and the step is
// symplectic and time-reversible: the energy error stays bounded, O(dt²), with no drift.
#include "granflow/core/vec.hpp"
#include "granflow/dem/shape/quaternion.hpp"

namespace granflow::dem {

/// L += (dt/2) torque, both in the world frame.
inline void rotation_half_kick(Vec3& L, const Vec3& torque, double dt) {
  L += (0.5 * dt) * torque;
}

/// The free rotation of the orientation q over dt with world angular momentum L and principal
/// moments I (q is renormalised at the end).
inline void free_rotation_step(Quaternion& q, const Vec3& L, const Vec3& I, double dt) {
  auto flow = [&](int k, double h) {
    const double Lk = q.rotate_inverse(L)[k];
    q = q * Quaternion::about_axis(k, Lk / I[k] * h);
  };
  const double h = 0.5 * dt;
  flow(2, h);
  flow(1, h);
  flow(0, dt);
  flow(1, h);
  flow(2, h);
  q = q.normalized();
}

/// The angular velocity in the world frame, ω = R I⁻¹ Rᵀ L.
inline Vec3 angular_velocity(const Quaternion& q, const Vec3& L, const Vec3& I) {
  const Vec3 lb = q.rotate_inverse(L);
  return q.rotate(Vec3{{lb[0] / I[0], lb[1] / I[1], lb[2] / I[2]}});
}

/// The world angular momentum of a body turning at the world angular velocity ω.
inline Vec3 angular_momentum(const Quaternion& q, const Vec3& omega, const Vec3& I) {
  const Vec3 wb = q.rotate_inverse(omega);
  return q.rotate(Vec3{{I[0] * wb[0], I[1] * wb[1], I[2] * wb[2]}});
}

/// The kinetic energy of rotation Σ_k L_k²/(2 I_k).
inline double rotational_energy(const Quaternion& q, const Vec3& L, const Vec3& I) {
  const Vec3 lb = q.rotate_inverse(L);
  return 0.5 * (lb[0] * lb[0] / I[0] + lb[1] * lb[1] / I[1] + lb[2] * lb[2] / I[2]);
}

}  // namespace granflow::dem

// The rotation of 3D grains (docs/dem.md "Shaped grains"): quaternion algebra against rotation
// matrices, and the splitting integrator on the free asymmetric top (conservation), the
// intermediate-axis instability, the torque-free precession of a symmetric top, and a constant
// torque about a principal axis.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "granflow/dem/shape/quaternion.hpp"
#include "granflow/dem/shape/rigid_rotation.hpp"

using namespace granflow;
using namespace granflow::dem;

namespace {

Quaternion random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Quaternion{n(rng), n(rng), n(rng), n(rng)}.normalized();
}

Mat3 product(const Mat3& a, const Mat3& b) {
  Mat3 m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) m[i][j] += a[i][k] * b[k][j];
  return m;
}

std::string scientific(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

/// The body axis k in the world frame.
Vec3 body_axis(const Quaternion& q, int k) {
  Vec3 e{};
  e[k] = 1.0;
  return q.rotate(e);
}

}  // namespace

// Quaternions: the rotation of a vector equals the matrix's, the product is the matrix product,
// matrix → quaternion → matrix is the identity (and gives ±q back), the matrix is orthogonal,
// rotate_inverse undoes rotate, and about_axis turns about the body axis: all to 1e-14.
TEST(RigidRotation, QuaternionsMatchRotationMatrices) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Quaternion p = random_rotation(rng), q = random_rotation(rng);
    const Vec3 v{{n(rng), n(rng), n(rng)}};
    const Mat3 mp = p.to_matrix(), mq = q.to_matrix(), mpq = (p * q).to_matrix();
    const Mat3 prod = product(mp, mq);
    const Vec3 rv = q.rotate(v), mv = mq * v, back = q.rotate_inverse(rv);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(rv[i], mv[i], 1e-14 * norm(v));
      EXPECT_NEAR(back[i], v[i], 1e-14 * norm(v));
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(mpq[i][j], prod[i][j], 1e-14);
        double qtq = 0.0;
        for (int m = 0; m < 3; ++m) qtq += mq[m][i] * mq[m][j];
        EXPECT_NEAR(qtq, i == j ? 1.0 : 0.0, 1e-14);
      }
    }
    const Quaternion r = Quaternion::from_matrix(mq);
    const double sign = r.w * q.w + r.x * q.x + r.y * q.y + r.z * q.z > 0.0 ? 1.0 : -1.0;
    EXPECT_NEAR(r.w, sign * q.w, 1e-14);
    EXPECT_NEAR(r.x, sign * q.x, 1e-14);
    EXPECT_NEAR(r.y, sign * q.y, 1e-14);
    EXPECT_NEAR(r.z, sign * q.z, 1e-14);
    // q ⊗ about_axis(k, θ): the body axis k stays, the others turn about it by θ.
    const int axis = k % 3;
    const double theta = 0.1 * k;
    const Quaternion t = q * Quaternion::about_axis(axis, theta);
    const Vec3 ek = body_axis(q, axis), e1 = body_axis(q, (axis + 1) % 3),
               e2 = body_axis(q, (axis + 2) % 3);
    const Vec3 turned = body_axis(t, (axis + 1) % 3),
               expect = std::cos(theta) * e1 + std::sin(theta) * e2;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(body_axis(t, axis)[i], ek[i], 1e-14);
      EXPECT_NEAR(turned[i], expect[i], 1e-14);
    }
  }
  // Rotations of π: from_matrix takes the diagonal branches.
  for (int axis = 0; axis < 3; ++axis) {
    const Quaternion q = Quaternion::about_axis(axis, M_PI);
    const Quaternion r = Quaternion::from_matrix(q.to_matrix());
    EXPECT_NEAR(std::abs(r.w * q.w + r.x * q.x + r.y * q.y + r.z * q.z), 1.0, 1e-15);
  }
  const Quaternion unnormalised{2.0, 0.0, 1.0, 0.0};
  EXPECT_NEAR(unnormalised.normalized().norm(), 1.0, 1e-15);
}

// The free asymmetric top, I = (1, 2, 3), ω0 = (1, 0.5, −0.7) (generic, |ω0| dt = 1.3e-3):
// over 10^4 steps of dt = 1e-3 the energy stays within 1e-6 relative (O(dt²) and bounded: no
// larger over 10 times as many steps). The world angular momentum L is the state the free step
// holds fixed, so it is conserved by construction; its body components (through q) keep |L| to
// 1e-13 relative.
TEST(RigidRotation, FreeAsymmetricTopConservesEnergyAndMomentum) {
  const Vec3 I{{1.0, 2.0, 3.0}};
  Quaternion q = Quaternion::from_axis_angle(Vec3{{0.6, 0.0, 0.8}}, 0.7);
  Vec3 L = angular_momentum(q, q.rotate(Vec3{{1.0, 0.5, -0.7}}), I);
  const Vec3 L0 = L;
  const double E0 = rotational_energy(q, L, I);
  const double dt = 1e-3;
  double worst_energy = 0.0, worst_l = 0.0, worst_body = 0.0, late_energy = 0.0;
  for (int step = 1; step <= 100000; ++step) {
    rotation_half_kick(L, Vec3{}, dt);
    free_rotation_step(q, L, I, dt);
    rotation_half_kick(L, Vec3{}, dt);
    const double e = std::abs(rotational_energy(q, L, I) / E0 - 1.0);
    if (step <= 10000)
      worst_energy = std::max(worst_energy, e);
    else
      late_energy = std::max(late_energy, e);
    worst_l = std::max(worst_l, norm(L - L0) / norm(L0));
    worst_body = std::max(worst_body, std::abs(norm(q.rotate_inverse(L)) / norm(L0) - 1.0));
  }
  EXPECT_LT(worst_energy, 1e-6);
  EXPECT_LT(late_energy, 1.5 * worst_energy);  // bounded, no drift
  EXPECT_LT(worst_l, 1e-12);
  EXPECT_LT(worst_body, 1e-13);
  EXPECT_NEAR(std::abs(q.norm() - 1.0), 0.0, 1e-15);
  RecordProperty("body_momentum_norm_error", scientific(worst_body));
  RecordProperty("energy_error_10k_steps", scientific(worst_energy));
  RecordProperty("energy_error_100k_steps", scientific(std::max(worst_energy, late_energy)));
}

// The intermediate-axis (Dzhanibekov) instability, I = (1, 2, 3): spin ω = 5 about body axis 2
// with a perturbation of 1e-4 flips that axis (its projection on L falls below −0.9 within
// t = 10; the e-folding rate is ω √((I2 − I1)(I3 − I2)/(I1 I3)) = 2.9/s), while the same spin
// about axis 1 or 3 stays within 1e-3 of L's direction.
TEST(RigidRotation, IntermediateAxisFlipsOthersStay) {
  const Vec3 I{{1.0, 2.0, 3.0}};
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 w{{1e-4, 1e-4, 1e-4}};
    w[axis] = 5.0;
    Quaternion q;
    Vec3 L = angular_momentum(q, w, I);
    const Vec3 l = L / norm(L);
    double lowest = 1.0;
    const double dt = 1e-3;
    for (int step = 0; step < 10000; ++step) {
      rotation_half_kick(L, Vec3{}, dt);
      free_rotation_step(q, L, I, dt);
      rotation_half_kick(L, Vec3{}, dt);
      lowest = std::min(lowest, dot(body_axis(q, axis), l));
    }
    if (axis == 1)
      EXPECT_LT(lowest, -0.9);
    else
      EXPECT_GT(lowest, 1.0 - 1e-3) << axis;
  }
}

namespace {

/// Over t = 10 of the torque-free symmetric top I = (1, 1, 2.5) at step dt: the relative errors
/// of the body-frame and world-frame precession rates (below) and the largest change of the
/// angle between the symmetry axis and L (its cosine).
std::array<double, 3> symmetric_top_errors(double dt) {
  const double I1 = 1.0, I3 = 2.5;
  const Vec3 I{{I1, I1, I3}};
  Quaternion q = Quaternion::from_axis_angle(Vec3{{0.0, 0.6, 0.8}}, 0.4);
  Vec3 L = angular_momentum(q, q.rotate(Vec3{{0.3, 0.0, 2.0}}), I);
  const Vec3 l = L / norm(L);
  const Vec3 lb0 = q.rotate_inverse(L);
  const double body_rate = lb0[2] * (I3 - I1) / (I1 * I3), world_rate = norm(L) / I1;
  const double cone = dot(body_axis(q, 2), l);
  // Unwrapped angles: of L's body x–y components (parallel to ω's, I1 = I2), and of the symmetry
  // axis' component normal to L about L.
  const Vec3 ref = body_axis(q, 2) - cone * l, ref2 = cross(l, ref);
  double body_angle = 0.0, world_angle = 0.0, last_b = std::atan2(lb0[1], lb0[0]), last_w = 0.0;
  const int steps = static_cast<int>(std::lround(10.0 / dt));
  double worst_cone = 0.0;
  for (int step = 0; step < steps; ++step) {
    rotation_half_kick(L, Vec3{}, dt);
    free_rotation_step(q, L, I, dt);
    rotation_half_kick(L, Vec3{}, dt);
    const Vec3 lb = q.rotate_inverse(L);
    const double ab = std::atan2(lb[1], lb[0]);
    body_angle += std::remainder(ab - last_b, 2.0 * M_PI);
    last_b = ab;
    const Vec3 e3 = body_axis(q, 2);
    const double aw = std::atan2(dot(e3, ref2), dot(e3, ref));
    world_angle += std::remainder(aw - last_w, 2.0 * M_PI);
    last_w = aw;
    worst_cone = std::max(worst_cone, std::abs(dot(e3, l) - cone));
  }
  const double t = steps * dt;
  return {body_angle / t / body_rate - 1.0, world_angle / t / world_rate - 1.0, worst_cone};
}

}  // namespace

// The torque-free symmetric top, I1 = I2 = 1, I3 = 2.5: in the body frame ω's component normal
// to the symmetry axis turns about it at Ω = (I3 − I1) ω3 / I1 = L3 (I3 − I1)/(I1 I3) (Euler's
// equations; Goldstein, Classical Mechanics, §5.6), and in the world frame the symmetry axis
// precesses about L at |L|/I1 on a cone of constant angle. At dt = 1e-3 (|ω| dt ≈ 2e-3) both rates
// agree to 1e-5 relative and the cone's cosine stays within 1e-7; halving dt divides the rate
// errors by 4 ± 0.5 (second order).
TEST(RigidRotation, SymmetricTopPrecessesAtTheAnalyticRate) {
  const auto e1 = symmetric_top_errors(1e-3), e2 = symmetric_top_errors(5e-4);
  EXPECT_LT(std::abs(e1[0]), 1e-5);
  EXPECT_LT(std::abs(e1[1]), 1e-5);
  EXPECT_LT(e1[2], 1e-7);
  EXPECT_NEAR(e1[0] / e2[0], 4.0, 0.5);
  EXPECT_NEAR(e1[1] / e2[1], 4.0, 0.5);
  RecordProperty("body_rate_error", scientific(e1[0]));
  RecordProperty("world_rate_error", scientific(e1[1]));
  RecordProperty("cone_error", scientific(e1[2]));
}

// A constant world torque τ along body axis 1 from rest: L = τ t exactly, and the body turns
// about that fixed axis by τ t²/(2 I1) (velocity Verlet is exact for constant torque) to 1e-12.
TEST(RigidRotation, ConstantTorqueAboutPrincipalAxis) {
  const Vec3 I{{0.5, 2.0, 3.0}};
  Quaternion q = Quaternion::from_axis_angle(Vec3{{0.0, 0.0, 1.0}}, 0.3);
  const Vec3 axis = body_axis(q, 0), e2 = body_axis(q, 1), e3 = body_axis(q, 2);
  const Vec3 tau = 0.2 * axis;
  Vec3 L{};
  const double dt = 1e-3;
  const int steps = 1000;
  for (int step = 0; step < steps; ++step) {
    rotation_half_kick(L, tau, dt);
    free_rotation_step(q, L, I, dt);
    rotation_half_kick(L, tau, dt);
  }
  const double t = steps * dt, angle = 0.2 * t * t / (2.0 * I[0]);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(L[i], tau[i] * t, 1e-14);
    EXPECT_NEAR(body_axis(q, 0)[i], axis[i], 1e-12);
    EXPECT_NEAR(body_axis(q, 1)[i], std::cos(angle) * e2[i] + std::sin(angle) * e3[i], 1e-12);
  }
  const Vec3 w = angular_velocity(q, L, I);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(w[i], tau[i] * t / I[0], 1e-13);
}

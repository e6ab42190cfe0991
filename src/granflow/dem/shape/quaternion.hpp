#pragma once
// Unit quaternions for the orientation of 3D grains: q = (w, x, y, z) maps body vectors to world
// vectors, v_world = q v_body q*. Hamilton's convention (i² = j² = k² = ijk = −1), so that
// q1 ⊗ q2 is "first q2, then q1", like the product of their rotation matrices.
#include <array>
#include <cmath>

#include "granflow/core/vec.hpp"

namespace granflow::dem {

/// A 3 × 3 matrix by rows.
using Mat3 = std::array<Vec3, 3>;

inline Vec3 operator*(const Mat3& m, const Vec3& v) {
  return Vec3{{dot(m[0], v), dot(m[1], v), dot(m[2], v)}};
}

struct Quaternion {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;

  /// The rotation by `angle` about the unit `axis`.
  static Quaternion from_axis_angle(const Vec3& axis, double angle) {
    const double s = std::sin(0.5 * angle);
    return Quaternion{std::cos(0.5 * angle), s * axis[0], s * axis[1], s * axis[2]};
  }
  /// The rotation by `angle` about body axis k (0, 1, 2).
  static Quaternion about_axis(int k, double angle) {
    Quaternion q{std::cos(0.5 * angle), 0.0, 0.0, 0.0};
    const double s = std::sin(0.5 * angle);
    (k == 0 ? q.x : (k == 1 ? q.y : q.z)) = s;
    return q;
  }

  Vec3 vector() const { return Vec3{{x, y, z}}; }
  Quaternion conjugate() const { return Quaternion{w, -x, -y, -z}; }
  double norm() const { return std::sqrt(w * w + x * x + y * y + z * z); }
  /// q/|q|: removes the round-off drift of |q| from 1.
  Quaternion normalized() const {
    const double s = 1.0 / norm();
    return Quaternion{s * w, s * x, s * y, s * z};
  }

  /// The Hamilton product.
  friend Quaternion operator*(const Quaternion& p, const Quaternion& q) {
    return Quaternion{p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z,
                      p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
                      p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x,
                      p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w};
  }

  /// q v q* for a unit q, as v + 2w (r × v) + 2 r × (r × v) with r the vector part (fewer
  /// operations than two products).
  Vec3 rotate(const Vec3& v) const {
    const Vec3 r = vector();
    const Vec3 t = 2.0 * cross(r, v);
    return v + w * t + cross(r, t);
  }
  /// q* v q: world to body.
  Vec3 rotate_inverse(const Vec3& v) const { return conjugate().rotate(v); }

  /// The rotation matrix of a unit q (body → world: its columns are the body axes in the world).
  Mat3 to_matrix() const {
    const double xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z;
    const double wx = w * x, wy = w * y, wz = w * z;
    return Mat3{Vec3{{1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy)}},
                Vec3{{2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx)}},
                Vec3{{2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy)}}};
  }
  /// The unit quaternion (w >= 0) of a rotation matrix, by Shepperd's method (1978, J. Guidance
  /// Control 1:223): the largest of 4w², 4x², 4y², 4z² from the trace and diagonal, the other
  /// components from the off-diagonal sums and differences divided by it (no cancellation).
  static Quaternion from_matrix(const Mat3& m) {
    const double tr = m[0][0] + m[1][1] + m[2][2];
    Quaternion q;
    if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
      const double s = 2.0 * std::sqrt(1.0 + tr);  // 4w
      q = Quaternion{0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s,
                     (m[1][0] - m[0][1]) / s};
    } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
      const double s = 2.0 * std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);  // 4x
      q = Quaternion{(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s,
                     (m[0][2] + m[2][0]) / s};
    } else if (m[1][1] >= m[2][2]) {
      const double s = 2.0 * std::sqrt(1.0 - m[0][0] + m[1][1] - m[2][2]);  // 4y
      q = Quaternion{(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s,
                     (m[1][2] + m[2][1]) / s};
    } else {
      const double s = 2.0 * std::sqrt(1.0 - m[0][0] - m[1][1] + m[2][2]);  // 4z
      q = Quaternion{(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s,
                     0.25 * s};
    }
    if (q.w < 0.0) q = Quaternion{-q.w, -q.x, -q.y, -q.z};
    return q.normalized();
  }
};

}  // namespace granflow::dem

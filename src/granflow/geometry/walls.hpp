#pragma once
// Rigid walls for DEM: one-sided planes (floor, back/end/side walls, a gate removed at a given
// time) and a cylinder with particles inside (the drum) rotating about z with an optional
// linear spin-up. PHYSICS.md §1 Walls, §3 cases. Plain data and inline queries: the force loop
// asks each wall by index, without virtual calls.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "granflow/core/frame.hpp"
#include "granflow/core/vec.hpp"

namespace granflow {

/// What a wall tells a particle it touches: the distance from the wall to the particle centre
/// along `normal` (unit, pointing from the wall into the particle), the wall's velocity at the
/// contact point and its angular velocity (for rolling resistance).
template <int D>
struct WallContact {
  double distance = 0.0;
  Vec<D> normal{};
  Vec<D> velocity{};
  Rot<D> omega{};
};

/// A one-sided plane through `point` with unit `normal` facing the particles. Active while
/// t < removal_time (the gate). `outline` gives the finite piece drawn in output.
template <int D>
struct PlaneWall {
  std::string name;
  Vec<D> point{};
  Vec<D> normal{};
  double removal_time = std::numeric_limits<double>::infinity();
  std::vector<Vec<D>> outline;  // 2 points (2D segment) or 4 (3D quad)
  Vec<D> velocity{};            // a moving plane (the packing lid); its owner moves `point`
};

/// The drum: a cylinder of `radius` about the z axis through `centre`, particles inside.
/// Ω(t) = 0 for t < 0, Ω·min(1, t/spin_up) after (spin_up = 0: Ω at once).
struct DrumWall {
  bool present = false;
  double radius = 0.0;
  double omega = 0.0;
  double spin_up = 0.0;
  double z_min = 0.0, z_max = 0.0;  // 3D output extent

  double omega_at(double t) const {
    if (t < 0.0) return 0.0;
    if (spin_up > 0.0 && t < spin_up) return omega * t / spin_up;
    return omega;
  }
  /// Rotation angle ∫Ω dt from t = 0 (the drum's phase, for output and checks).
  double angle_at(double t) const {
    if (t <= 0.0) return 0.0;
    if (spin_up > 0.0 && t < spin_up) return 0.5 * omega * t * t / spin_up;
    return spin_up > 0.0 ? 0.5 * omega * spin_up + omega * (t - spin_up) : omega * t;
  }
};

template <int D>
class WallSet {
 public:
  void add_plane(PlaneWall<D> p) {
    const double n = granflow::norm(p.normal);
    p.normal = p.normal / n;
    planes_.push_back(std::move(p));
  }
  void set_drum(const DrumWall& d) { drum_ = d; }
  /// Moves plane w to `point` with `velocity` (the velocity enters the contact velocity).
  void move_plane(int w, const Vec<D>& point, const Vec<D>& velocity) {
    planes_[w].point = point;
    planes_[w].velocity = velocity;
  }

  int count() const { return static_cast<int>(planes_.size()) + (drum_.present ? 1 : 0); }
  const std::vector<PlaneWall<D>>& planes() const { return planes_; }
  const DrumWall& drum() const { return drum_; }

  /// True if wall `w` is active at time t and within one radius `r` of the centre `x`.
  bool query(int w, const Vec<D>& x, double r, double t, WallContact<D>& c) const {
    if (w < static_cast<int>(planes_.size())) {
      const auto& p = planes_[w];
      if (t >= p.removal_time) return false;
      const double d = dot(x - p.point, p.normal);
      if (d >= r || d <= -r) return false;
      c.distance = d;
      c.normal = p.normal;
      c.velocity = p.velocity;
      c.omega = Rot<D>{};
      return true;
    }
    // Drum: distance measured in the xy plane.
    const double rho2 = x[0] * x[0] + x[1] * x[1];
    const double lim = drum_.radius - r;
    if (lim > 0.0 && rho2 <= lim * lim) return false;
    const double rho = std::sqrt(rho2);
    if (rho <= 0.0) return false;
    const double d = drum_.radius - rho;
    const double inv = 1.0 / rho;
    c.distance = d;
    c.normal = Vec<D>{};
    c.normal[0] = -x[0] * inv;
    c.normal[1] = -x[1] * inv;
    // Wall velocity at the contact point R x/|x|: Ω ẑ × r.
    const double om = drum_.omega_at(t);
    c.velocity = Vec<D>{};
    c.velocity[0] = -om * drum_.radius * x[1] * inv;
    c.velocity[1] = om * drum_.radius * x[0] * inv;
    if constexpr (D == 2)
      c.omega = om;
    else
      c.omega = Vec3{{0.0, 0.0, om}};
    return true;
  }

  /// Geometry for output at time t (removed gates omitted; the drum as a polyline / band).
  WallFrame frame(double t) const {
    WallFrame f;
    f.polygons = (D == 3);
    for (const auto& p : planes_) {
      if (t >= p.removal_time) continue;
      std::vector<int> cell;
      for (const auto& q : p.outline) {
        cell.push_back(static_cast<int>(f.points.size()));
        f.points.push_back(to3(q));
      }
      f.cells.push_back(std::move(cell));
    }
    if (drum_.present) {
      const int segs = 96;
      const double phase = drum_.angle_at(t);
      if constexpr (D == 2) {
        std::vector<int> cell;
        for (int k = 0; k <= segs; ++k) {
          const double a = phase + 2.0 * M_PI * (k % segs) / segs;
          cell.push_back(static_cast<int>(f.points.size()));
          f.points.push_back({drum_.radius * std::cos(a), drum_.radius * std::sin(a), 0.0});
        }
        f.cells.push_back(std::move(cell));
      } else {
        const int base = static_cast<int>(f.points.size());
        for (int k = 0; k < segs; ++k) {
          const double a = phase + 2.0 * M_PI * k / segs;
          f.points.push_back({drum_.radius * std::cos(a), drum_.radius * std::sin(a), drum_.z_min});
          f.points.push_back({drum_.radius * std::cos(a), drum_.radius * std::sin(a), drum_.z_max});
        }
        for (int k = 0; k < segs; ++k) {
          const int a = base + 2 * k, b = base + 2 * ((k + 1) % segs);
          f.cells.push_back({a, b, b + 1, a + 1});
        }
      }
    }
    return f;
  }

 private:
  std::vector<PlaneWall<D>> planes_;
  DrumWall drum_;
};

}  // namespace granflow

#pragma once
// The DEM particle store: structure of arrays, stable ids, reorderable indices.
#include <array>
#include <cstdint>
#include <vector>

#include "granflow/core/vec.hpp"
#include "granflow/dem/shape/superellipse.hpp"

namespace granflow::dem {

/// A grain's orientation: its angle about z in 2D, a unit quaternion (w, x, y, z) in 3D.
template <int D>
struct OrientationType;
template <>
struct OrientationType<2> {
  using type = double;
};
template <>
struct OrientationType<3> {
  using type = std::array<double, 4>;
};
template <int D>
using Orientation = typename OrientationType<D>::type;

template <int D>
struct Particles {
  std::vector<Vec<D>> x, v, f;    // position, velocity, force (contacts only; gravity separate)
  std::vector<Rot<D>> w, t;       // angular velocity, torque
  std::vector<Orientation<D>> q;  // orientation (integrated for shaped grains only)
  std::vector<double> r, m, inv_m, inv_i;
  std::vector<double> inv_roll;  // 1 / (I + m R²), for the EPSD rolling inertia I_r
  // 1 / the principal moments: about the body axes in 3D (the grain's rotation step), about z
  // in 2D (= inv_i).
  std::vector<Rot<D>> inv_ip;
  std::vector<std::uint32_t> id;
  std::vector<std::uint8_t> mat;

  std::size_t size() const { return x.size(); }
  /// f(array) for every per-particle array above, in this order (the checkpoint's). Resizing,
  /// removal, reordering, memory and checkpoints go through it: a new per-particle field is
  /// its declaration above and one line here.
  template <class F>
  void for_each_field(F&& f) {
    fields(*this, f);
  }
  template <class F>
  void for_each_field(F&& f) const {
    fields(*this, f);
  }

 private:
  template <class Self, class F>
  static void fields(Self& s, F& f) {
    f(s.x);
    f(s.v);
    f(s.f);
    f(s.w);
    f(s.t);
    f(s.q);
    f(s.r);
    f(s.m);
    f(s.inv_m);
    f(s.inv_i);
    f(s.inv_roll);
    f(s.inv_ip);
    f(s.id);
    f(s.mat);
  }
};

/// Mass and moment of inertia (PHYSICS.md §1): 2D disks are rods of length L, m = ρπR²L,
/// I = mR²/2; 3D spheres m = 4/3 ρπR³, I = 2/5 mR².
template <int D>
inline void mass_and_inertia(double radius, double density, double rod_length, double& m,
                             double& inertia) {
  if constexpr (D == 2) {
    m = density * M_PI * radius * radius * rod_length;
    inertia = 0.5 * m * radius * radius;
  } else {
    (void)rod_length;
    m = density * 4.0 / 3.0 * M_PI * radius * radius * radius;
    inertia = 0.4 * m * radius * radius;
  }
}

/// Mass and moment of inertia of a shaped 2D grain (docs/dem.md Shaped grains): its section
/// extruded over the rod length, m = ρ · area · L, I = ρ · L · ∫(x² + y²) dA.
inline void section_mass_and_inertia(const Superellipse& section, double density, double rod_length,
                                     double& m, double& inertia) {
  m = density * section.area() * rod_length;
  inertia = density * section.polar_moment() * rod_length;
}

}  // namespace granflow::dem

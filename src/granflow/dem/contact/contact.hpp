#pragma once
// One contact, shared by particle–particle and particle–wall pairs: the normal law (template),
// Mindlin tangential and EPSD rolling, composed (PHYSICS.md §1). Every function is a template
// on the number type T (contact/number.hpp): T = double is one contact, a lane type
// (contact_lanes.hpp) several at once, from the same source.
#include <type_traits>

#include "granflow/core/vec.hpp"
#include "granflow/dem/contact/normal_law_table.hpp"
#include "granflow/dem/contact/normal_laws.hpp"
#include "granflow/dem/contact/number.hpp"
#include "granflow/dem/contact/rolling_epsd.hpp"
#include "granflow/dem/contact/rot_ops.hpp"
#include "granflow/dem/contact/tangential_mindlin.hpp"

namespace granflow::dem {

/// The parameters of one material pair (or material–wall), precomputed once.
template <class T>
struct PairParamsOf {
  typename NormalParamsOf<T>::type normal;  // each normal law's, in the order of NormalLaws
  MindlinTangential::ParamsOf<T> tangential;
  EpsdRolling::ParamsOf<T> rolling;
};
using PairParams = PairParamsOf<double>;

/// The parameters of normal law `Law` in p.
template <class Law, class P>
GRANFLOW_DEM_INLINE auto& normal_params(P& p) {
  return std::get<normal_law_index<Law>()>(p.normal);
}

template <class T, int D>
struct ContactForceOf {
  VecOf<T, D> force{};  // total force on i (normal + tangential)
  VecOf<T, D> ft{};     // tangential part, for the torques
  RotOf<T, D> roll{};   // rolling torque on i (−roll on j)
  T fn{};
};
template <int D>
using ContactForce = ContactForceOf<double, D>;

/// n points from j to i, delta > 0 the overlap, vrel the contact-point velocity of i relative
/// to j, wrel = ω_i − ω_j. Torque on i: −R_i n × F_t + roll; on j: −R_j n × F_t − roll.
template <class Law, int D, class T>
GRANFLOW_DEM_INLINE ContactForceOf<T, D> resolve_contact(const PairParamsOf<T>& p,
                                                         const VecOf<T, D>& n, T delta,
                                                         const VecOf<T, D>& vrel,
                                                         const RotOf<T, D>& wrel, T r_eff, T m_eff,
                                                         T i_r, double dt, HistoryOf<T, D>& h) {
  const T vn = dot(vrel, n);
  const VecOf<T, D> vt = vrel - vn * n;
  const NormalResultOf<T> nr = Law::eval(normal_params<Law>(p), delta, vn, r_eff, m_eff);
  ContactForceOf<T, D> c;
  c.fn = nr.fn;
  c.ft = MindlinTangential::force(p.tangential, h.xi, n, vt, dt, nr.kt, nr.gamma_t, nr.fn);
  c.roll =
      EpsdRolling::torque(p.rolling, h.mk, tangent_part_of(wrel, n), nr.kn, r_eff, i_r, nr.fn, dt);
  c.force = nr.fn * n + c.ft;
  return c;
}

/// What a contact does to its two bodies: the force on i (−f on j) and the torques on i and j.
template <class T, int D>
struct PairForceOf {
  VecOf<T, D> f{};
  RotOf<T, D> ti{}, tj{};
};

/// One body of a contact: velocity, angular velocity, radius.
template <class T, int D>
struct BodyOf {
  VecOf<T, D> v;
  RotOf<T, D> w;
  T r;
};

/// Two touching particles (r2 = |d|² < rs², d = x_i − x_j, rs = R_i + R_j; PHYSICS.md §1
/// Contact geometry), with R*, m* and the rolling inertia I_r of the pair.
template <class Law, int D, class T>
GRANFLOW_DEM_INLINE PairForceOf<T, D> touching_pair(const PairParamsOf<T>& p, const VecOf<T, D>& d,
                                                    T r2, T rs, const BodyOf<T, D>& i,
                                                    const BodyOf<T, D>& j, T r_eff, T m_eff, T i_r,
                                                    double dt, HistoryOf<T, D>& h) {
  const T dist = Math<T>::sqrt(r2);
  const VecOf<T, D> n = d * (1.0 / dist);
  // v_rel = v_i − v_j − (R_i ω_i + R_j ω_j) × n
  const VecOf<T, D> vrel = i.v - j.v - cross(i.r * i.w + j.r * j.w, n);
  const RotOf<T, D> wrel = i.w - j.w;
  const ContactForceOf<T, D> c =
      resolve_contact<Law, D>(p, n, rs - dist, vrel, wrel, r_eff, m_eff, i_r, dt, h);
  // Each particle's own lever arm (PHYSICS.md §1 erratum): −R_i n on i, +R_j n on j.
  const RotOf<T, D> nxft = cross(n, c.ft);
  return {c.force, -i.r * nxft + c.roll, -j.r * nxft - c.roll};
}

/// A particle touching a wall: the wall's unit normal n (towards the particle), the distance
/// of the centre from it, and the wall's velocity and spin at the contact in place of a
/// partner's (R* = R_i, m* = m_i, I_r of the particle alone). The torque on i in ti.
template <class Law, int D, class T>
GRANFLOW_DEM_INLINE PairForceOf<T, D> touching_wall(const PairParamsOf<T>& p, const VecOf<T, D>& n,
                                                    T distance, const VecOf<T, D>& wall_v,
                                                    const RotOf<T, D>& wall_w,
                                                    const BodyOf<T, D>& i, T m, T i_r, double dt,
                                                    HistoryOf<T, D>& h) {
  const VecOf<T, D> vrel = i.v - wall_v - cross(i.r * i.w, n);
  const RotOf<T, D> wrel = i.w - wall_w;
  const ContactForceOf<T, D> c =
      resolve_contact<Law, D>(p, n, i.r - distance, vrel, wrel, i.r, m, i_r, dt, h);
  return {c.force, -i.r * cross(n, c.ft) + c.roll, RotOf<T, D>{}};
}

/// Two touching shaped grains (docs/dem.md "Shaped grains"): n from j to i, overlap δ, and each
/// grain's lever arm, its contact point minus its centre. The same laws as for spheres, with
/// the velocity of each contact point and the torque of the whole force about each centre;
/// for a sphere the arms are −R_i n and +R_j n and this is touching_pair.
template <class Law, int D, class T>
GRANFLOW_DEM_INLINE PairForceOf<T, D> touching_shaped_pair(
    const PairParamsOf<T>& p, const VecOf<T, D>& n, T delta, const VecOf<T, D>& arm_i,
    const VecOf<T, D>& arm_j, const BodyOf<T, D>& i, const BodyOf<T, D>& j, T r_eff, T m_eff, T i_r,
    double dt, HistoryOf<T, D>& h) {
  // v_rel = v_i + ω_i × arm_i − v_j − ω_j × arm_j
  const VecOf<T, D> vrel = i.v + cross(i.w, arm_i) - j.v - cross(j.w, arm_j);
  const RotOf<T, D> wrel = i.w - j.w;
  const ContactForceOf<T, D> c =
      resolve_contact<Law, D>(p, n, delta, vrel, wrel, r_eff, m_eff, i_r, dt, h);
  return {c.force, cross(arm_i, c.force) + c.roll, -cross(arm_j, c.force) - c.roll};
}

/// A shaped grain touching a wall: the wall's normal n (towards the grain), the overlap, the
/// grain's lever arm to its contact point, and the wall's velocity and spin there.
template <class Law, int D, class T>
GRANFLOW_DEM_INLINE PairForceOf<T, D> touching_shaped_wall(
    const PairParamsOf<T>& p, const VecOf<T, D>& n, T delta, const VecOf<T, D>& arm_i,
    const VecOf<T, D>& wall_v, const RotOf<T, D>& wall_w, const BodyOf<T, D>& i, T r_eff, T m,
    T i_r, double dt, HistoryOf<T, D>& h) {
  const VecOf<T, D> vrel = i.v + cross(i.w, arm_i) - wall_v;
  const RotOf<T, D> wrel = i.w - wall_w;
  const ContactForceOf<T, D> c =
      resolve_contact<Law, D>(p, n, delta, vrel, wrel, r_eff, m, i_r, dt, h);
  return {c.force, cross(arm_i, c.force) + c.roll, RotOf<T, D>{}};
}

}  // namespace granflow::dem

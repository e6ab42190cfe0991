#pragma once
// One contact, shared by particle–particle and particle–wall pairs: the normal law (template),
// Mindlin tangential and EPSD rolling, composed. PHYSICS.md §1.
#include "granflow/core/vec.hpp"
#include "granflow/dem/contact/normal_laws.hpp"
#include "granflow/dem/contact/rolling_epsd.hpp"
#include "granflow/dem/contact/rot_ops.hpp"
#include "granflow/dem/contact/tangential_mindlin.hpp"

namespace granflow::dem {

/// The parameters of one material pair (or material–wall), precomputed once.
struct PairParams {
  HertzNormal::Params hertz;
  LinearNormal::Params linear;
  MindlinTangential::Params tangential;
  EpsdRolling::Params rolling;
};

template <class Law>
const typename Law::Params& normal_params(const PairParams& p);
template <>
inline const HertzNormal::Params& normal_params<HertzNormal>(const PairParams& p) {
  return p.hertz;
}
template <>
inline const LinearNormal::Params& normal_params<LinearNormal>(const PairParams& p) {
  return p.linear;
}

/// Per-contact history: tangential spring ξ and rolling spring torque M_k.
template <int D>
struct ContactHistory {
  Vec<D> xi{};
  Rot<D> mk{};
};

template <int D>
struct ContactForce {
  Vec<D> force{};  // total force on i (normal + tangential)
  Vec<D> ft{};     // tangential part, for the torques
  Rot<D> roll{};   // rolling torque on i (−roll on j)
  double fn = 0.0;
};

/// n points from j to i, delta > 0 the overlap, vrel the contact-point velocity of i relative
/// to j, wrel = ω_i − ω_j. Torque on i: −R_i n × F_t + roll; on j: −R_j n × F_t − roll.
template <class Law, int D>
GRANFLOW_DEM_INLINE ContactForce<D> resolve_contact(const PairParams& p, const Vec<D>& n,
                                                    double delta, const Vec<D>& vrel,
                                                    const Rot<D>& wrel, double r_eff, double m_eff,
                                                    double i_r, double dt, ContactHistory<D>& h) {
  const double vn = dot(vrel, n);
  const Vec<D> vt = vrel - vn * n;
  const NormalResult nr = Law::eval(normal_params<Law>(p), delta, vn, r_eff, m_eff);
  ContactForce<D> c;
  c.fn = nr.fn;
  c.ft = MindlinTangential::force<D>(p.tangential, h.xi, n, vt, dt, nr.kt, nr.gamma_t, nr.fn);
  c.roll =
      EpsdRolling::torque(p.rolling, h.mk, tangent_part(wrel, n), nr.kn, r_eff, i_r, nr.fn, dt);
  c.force = nr.fn * n + c.ft;
  return c;
}

}  // namespace granflow::dem

// The lane kernel of contact_lanes.hpp, for one lane width: included once per width with
// GRANFLOW_LANE_NAMESPACE, GRANFLOW_LANE_WIDTH (4 or 8) and GRANFLOW_LANE_TARGET defined.
namespace granflow::dem::GRANFLOW_LANE_NAMESPACE {

inline constexpr int kWidth = GRANFLOW_LANE_WIDTH;
using Real = double __attribute__((vector_size(8 * kWidth)));     // kWidth contacts
using Mask = long long __attribute__((vector_size(8 * kWidth)));  // all bits set where true

#define GRANFLOW_LANES [[gnu::always_inline, gnu::target(GRANFLOW_LANE_TARGET)]] inline

GRANFLOW_LANES Real sqrt(Real a) {
#if GRANFLOW_LANE_WIDTH == 4
  return _mm256_sqrt_pd(a);
#else
  return _mm512_mask_sqrt_pd(a, 0xff, a);  // all lanes (no undefined source operand)
#endif
}
GRANFLOW_LANES Real abs(Real a) {
  constexpr long long kMagnitude = 0x7fffffffffffffffLL;  // all bits but the sign
  Mask magnitude;
  for (int l = 0; l < kWidth; ++l) magnitude[l] = kMagnitude;
  return (Real)((Mask)a & magnitude);
}
GRANFLOW_LANES Real select(Mask m, Real a, Real b) {
  return m ? a : b;
}
GRANFLOW_LANES Real splat(double a) {
  Real r;
  for (int l = 0; l < kWidth; ++l) r[l] = a;
  return r;
}
/// Lane l = get(l).
template <class Get>
GRANFLOW_LANES Real gather(Get&& get) {
  Real r;
  for (int l = 0; l < kWidth; ++l) r[l] = get(l);
  return r;
}

/// Rotations have one component in 2D (about z) and three in 3D.
template <int D>
inline constexpr int kRotComponents = D == 2 ? 1 : 3;

/// The inputs of kWidth contacts, lane l the l-th: n from j to i as in contact.hpp.
template <int D>
struct PairInput {
  Real d[D];                                          // x_i − x_j
  Real vi[D], vj[D];                                  // velocities
  Real wi[kRotComponents<D>], wj[kRotComponents<D>];  // angular velocities
  Real ri, rj, rs;                                    // radii and R_i + R_j
  Real r_eff, m_eff, i_r;  // pair constants (PHYSICS.md §1 Effective properties)
  Real e_star, g_star, damp_n, damp_t, mu, mu_r, eta_r;  // PairParams
  Mask clamp;                                            // F_n ≥ 0
  Real xi[D], mk[kRotComponents<D>];                     // history, updated in place

  /// The same PairParams in every lane.
  GRANFLOW_LANES void set_params(const PairParams& p) {
    e_star = splat(p.hertz.e_star);
    g_star = splat(p.hertz.g_star);
    damp_n = splat(p.hertz.damp_n);
    damp_t = splat(p.hertz.damp_t);
    mu = splat(p.tangential.mu);
    mu_r = splat(p.rolling.mu_r);
    eta_r = splat(p.rolling.eta_r);
    const long long c = p.hertz.clamp ? -1LL : 0LL;
    for (int l = 0; l < kWidth; ++l) clamp[l] = c;
  }
  /// Lane l's PairParams from p[l].
  GRANFLOW_LANES void set_params(const PairParams* const (&p)[kWidth]) {
    e_star = gather([&](int l) { return p[l]->hertz.e_star; });
    g_star = gather([&](int l) { return p[l]->hertz.g_star; });
    damp_n = gather([&](int l) { return p[l]->hertz.damp_n; });
    damp_t = gather([&](int l) { return p[l]->hertz.damp_t; });
    mu = gather([&](int l) { return p[l]->tangential.mu; });
    mu_r = gather([&](int l) { return p[l]->rolling.mu_r; });
    eta_r = gather([&](int l) { return p[l]->rolling.eta_r; });
    for (int l = 0; l < kWidth; ++l) clamp[l] = p[l]->hertz.clamp ? -1LL : 0LL;
  }
};

template <int D>
struct PairOutput {
  Real f[D];                                          // force on i (−f on j)
  Real ti[kRotComponents<D>], tj[kRotComponents<D>];  // torques on i and j
};

/// 0 + a·b + …, the order of core/vec.hpp's dot (0 + x turns −0 into +0, as there).
template <int D>
GRANFLOW_LANES Real dot(const Real (&a)[D], const Real (&b)[D]) {
  Real s = splat(0.0);
  for (int k = 0; k < D; ++k) s += a[k] * b[k];
  return s;
}

/// arm × n for a spin-like arm (ω ẑ × n in 2D), as core/vec.hpp's cross.
template <int D>
GRANFLOW_LANES void spin_cross(const Real (&arm)[kRotComponents<D>], const Real (&n)[D],
                               Real (&out)[D]) {
  if constexpr (D == 2) {
    out[0] = -arm[0] * n[1];
    out[1] = arm[0] * n[0];
  } else {
    out[0] = arm[1] * n[2] - arm[2] * n[1];
    out[1] = arm[2] * n[0] - arm[0] * n[2];
    out[2] = arm[0] * n[1] - arm[1] * n[0];
  }
}

template <int D>
GRANFLOW_LANES void resolve(PairInput<D>& in, const Real (&n)[D], Real delta, const Real (&vrel)[D],
                            const Real (&wrel)[kRotComponents<D>], double dt, PairOutput<D>& out);

/// kWidth touching particle pairs (δ > 0 in every lane): the forces and torques, and the updated
/// history. Mirrors DemSystem::pair_force line by line.
template <int D>
GRANFLOW_LANES void hertz_pair(PairInput<D>& in, double dt, PairOutput<D>& out) {
  constexpr int R = kRotComponents<D>;
  const Real dist = sqrt(dot<D>(in.d, in.d));
  const Real inv = 1.0 / dist;
  Real n[D];
  for (int k = 0; k < D; ++k) n[k] = in.d[k] * inv;
  // v_rel = v_i − v_j − (R_i ω_i + R_j ω_j) × n
  Real arm[R], vrel[D];
  for (int k = 0; k < R; ++k) arm[k] = in.wi[k] * in.ri + in.wj[k] * in.rj;
  Real rot_n[D];
  spin_cross<D>(arm, n, rot_n);
  for (int k = 0; k < D; ++k) vrel[k] = in.vi[k] - in.vj[k] - rot_n[k];
  Real wrel[R];
  for (int k = 0; k < R; ++k) wrel[k] = in.wi[k] - in.wj[k];
  const Real delta = in.rs - dist;
  resolve<D>(in, n, delta, vrel, wrel, dt, out);
}

/// kWidth touching particle–wall contacts: the wall's normal n, its distance from the centre
/// and its velocity and spin at the contact in place of particle j. Mirrors
/// DemSystem::wall_forces (R* = R_i, m* = m_i).
template <int D>
GRANFLOW_LANES void hertz_wall(PairInput<D>& in, const Real (&n)[D], Real distance, double dt,
                               PairOutput<D>& out) {
  constexpr int R = kRotComponents<D>;
  Real arm[R], rot_n[D], vrel[D], wrel[R];
  for (int k = 0; k < R; ++k) arm[k] = in.wi[k] * in.ri;
  spin_cross<D>(arm, n, rot_n);
  for (int k = 0; k < D; ++k) vrel[k] = in.vi[k] - in.vj[k] - rot_n[k];
  for (int k = 0; k < R; ++k) wrel[k] = in.wi[k] - in.wj[k];
  resolve<D>(in, n, in.ri - distance, vrel, wrel, dt, out);
}

/// resolve_contact<HertzNormal> + MindlinTangential + EpsdRolling, and the torques on i and
/// j with each particle's own lever arm (PHYSICS.md §1 erratum).
template <int D>
GRANFLOW_LANES void resolve(PairInput<D>& in, const Real (&n)[D], Real delta, const Real (&vrel)[D],
                            const Real (&wrel)[kRotComponents<D>], double dt, PairOutput<D>& out) {
  constexpr int R = kRotComponents<D>;
  const Real zero = splat(0.0);
  // resolve_contact: normal and tangential relative velocity.
  const Real vn = dot<D>(vrel, n);
  Real vt[D];
  for (int k = 0; k < D; ++k) vt[k] = vrel[k] - n[k] * vn;

  // HertzNormal::eval
  const Real root = sqrt(in.r_eff * delta);
  const Real kn = ((4.0 / 3.0) * in.e_star) * root;
  const Real kt = (8.0 * in.g_star) * root;
  const Real q = sqrt(in.m_eff * root);
  const Real fraw = kn * delta - (in.damp_n * q) * vn;
  const Real fn = select(in.clamp, select(fraw < 0.0, zero, fraw), fraw);
  const Real gamma_t = in.damp_t * q;

  // MindlinTangential::force: rotate the spring onto the tangent plane, keeping its length.
  Real(&xi)[D] = in.xi;
  const Real len2 = dot<D>(xi, xi);
  const Real xin = dot<D>(xi, n);
  Real xp[D];
  for (int k = 0; k < D; ++k) xp[k] = xi[k] - n[k] * xin;
  const Real now2 = dot<D>(xp, xp);
  const Real scale = sqrt(len2 / now2);
  for (int k = 0; k < D; ++k)
    xi[k] = select(len2 > 0.0, select(now2 > 0.0, xp[k] * scale, xp[k]), xi[k]);
  for (int k = 0; k < D; ++k) xi[k] += vt[k] * dt;
  Real fs[D];
  for (int k = 0; k < D; ++k) fs[k] = xi[k] * (-kt);
  const Real fs2 = dot<D>(fs, fs);
  const Real limit = in.mu * abs(fn);
  const Mask slide = (fs2 > limit * limit) | (limit <= 0.0);
  const Real to_limit = limit / sqrt(fs2);
  const Real inv_kt = -1.0 / kt;
  Real ft[D];
  for (int k = 0; k < D; ++k) {
    const Real ft_slide = select(fs2 > 0.0, fs[k] * to_limit, zero);
    const Real xi_slide = select(kt > 0.0, ft_slide * inv_kt, zero);
    ft[k] = select(slide, ft_slide, fs[k] - vt[k] * gamma_t);
    xi[k] = select(slide, xi_slide, xi[k]);
  }

  // EpsdRolling::torque, with ω_r the part of ω_rel that is not a spin about n.
  Real wr[R];
  if constexpr (D == 2) {
    wr[0] = wrel[0];
  } else {
    const Real wn = dot<D>(wrel, n);
    for (int k = 0; k < R; ++k) wr[k] = wrel[k] - n[k] * wn;
  }
  Real(&mk)[R] = in.mk;
  const Real kr = (((2.25 * kn) * in.mu_r) * in.mu_r * in.r_eff) * in.r_eff;
  for (int k = 0; k < R; ++k) mk[k] -= wr[k] * (kr * dt);
  const Real cap = (in.mu_r * in.r_eff) * abs(fn);
  Real mag;
  if constexpr (D == 2)
    mag = abs(mk[0]);
  else
    mag = sqrt(dot<R>(mk, mk));
  const Mask capped = mag > cap;
  const Real to_cap = cap / mag;
  const Real damp = (2.0 * in.eta_r) * sqrt(in.i_r * kr);
  const Mask off = in.mu_r <= 0.0;
  Real roll[R];
  for (int k = 0; k < R; ++k) {
    const Real mk_capped = select(mag > 0.0, mk[k] * to_cap, zero);
    roll[k] = select(off, zero, select(capped, mk_capped, mk[k] - wr[k] * damp));
    mk[k] = select(off, zero, select(capped, mk_capped, mk[k]));
  }

  // Force and each particle's own lever arm (PHYSICS.md §1 erratum).
  for (int k = 0; k < D; ++k) out.f[k] = n[k] * fn + ft[k];
  Real nxft[R];
  if constexpr (D == 2) {
    nxft[0] = n[0] * ft[1] - n[1] * ft[0];
  } else {
    nxft[0] = n[1] * ft[2] - n[2] * ft[1];
    nxft[1] = n[2] * ft[0] - n[0] * ft[2];
    nxft[2] = n[0] * ft[1] - n[1] * ft[0];
  }
  for (int k = 0; k < R; ++k) {
    out.ti[k] = nxft[k] * (-in.ri) + roll[k];
    out.tj[k] = nxft[k] * (-in.rj) - roll[k];
  }
}

}  // namespace granflow::dem::GRANFLOW_LANE_NAMESPACE

#undef GRANFLOW_LANES

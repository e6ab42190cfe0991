// The lane number type of contact_lanes.hpp for one lane width, and the contact kernels of
// contact.hpp instantiated on it: included once per width with GRANFLOW_LANE_NAMESPACE,
// GRANFLOW_LANE_WIDTH (4 or 8) and GRANFLOW_LANE_TARGET defined.
namespace granflow::dem::GRANFLOW_LANE_NAMESPACE {

inline constexpr int kWidth = GRANFLOW_LANE_WIDTH;
using Real = double __attribute__((vector_size(8 * kWidth)));     // kWidth contacts
using Mask = long long __attribute__((vector_size(8 * kWidth)));  // all bits set where true

}  // namespace granflow::dem::GRANFLOW_LANE_NAMESPACE

namespace granflow::dem {

template <>
struct Math<GRANFLOW_LANE_NAMESPACE::Real> {
  using Real = GRANFLOW_LANE_NAMESPACE::Real;
  using Mask = GRANFLOW_LANE_NAMESPACE::Mask;
  static constexpr int kWidth = GRANFLOW_LANE_NAMESPACE::kWidth;
  static Mask mask(bool b) {
    Mask m;
    for (int l = 0; l < kWidth; ++l) m[l] = b ? -1LL : 0LL;
    return m;
  }
  // Not always_inline: an intrinsic of the target may only be inlined into a function of the
  // target, and the laws that call this are not. The lane entry points below are `flatten`,
  // which inlines the whole call tree into them, this included.
  [[gnu::target(GRANFLOW_LANE_TARGET)]] static inline Real sqrt(Real a) {
#if GRANFLOW_LANE_WIDTH == 4
    return _mm256_sqrt_pd(a);
#else
    return _mm512_mask_sqrt_pd(a, 0xff, a);  // all lanes (no undefined source operand)
#endif
  }
  GRANFLOW_DEM_INLINE static Real abs(Real a) {
    constexpr long long kMagnitude = 0x7fffffffffffffffLL;  // all bits but the sign
    Mask magnitude;
    for (int l = 0; l < kWidth; ++l) magnitude[l] = kMagnitude;
    return (Real)((Mask)a & magnitude);
  }
  // A comparison gives a vector of `long`, Mask is of `long long`: either is taken.
  template <class M, class V>
  GRANFLOW_DEM_INLINE static V select(const M& m, const V& a, const V& b) {
    return select_lanes(m, a, b);
  }
  /// Both sides computed, then selected lane by lane: a branch per lane is no option.
  template <class M, class A, class B>
  GRANFLOW_DEM_INLINE static auto choose(const M& m, A&& a, B&& b) {
    const auto x = a();
    const auto y = b();
    return select_lanes(m, x, y);
  }
};

}  // namespace granflow::dem

namespace granflow::dem::GRANFLOW_LANE_NAMESPACE {

#define GRANFLOW_LANES [[gnu::always_inline, gnu::target(GRANFLOW_LANE_TARGET)]] inline
// The entry points: the target's instructions, and every call below inlined (see Math::sqrt).
#define GRANFLOW_LANE_KERNEL \
  [[gnu::always_inline, gnu::flatten, gnu::target(GRANFLOW_LANE_TARGET)]] inline

template <int D>
using V = VecOf<Real, D>;
template <int D>
using R = RotOf<Real, D>;
template <int D>
using Body = BodyOf<Real, D>;
template <int D>
using History = HistoryOf<Real, D>;
template <int D>
using PairForce = PairForceOf<Real, D>;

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

/// Lane l of a lane parameter `to` set to the double (or bool) `from`. No target: called from
/// lambdas, which do not take their function's.
GRANFLOW_DEM_INLINE void put_lane(Real& to, int l, double from) {
  to[l] = from;
}
GRANFLOW_DEM_INLINE void put_lane(Mask& to, int l, bool from) {
  to[l] = from ? -1LL : 0LL;
}

/// The lane parameters of law `Law` with Mindlin and EPSD: the same PairParams in every lane.
template <class Law>
GRANFLOW_LANES void set_params(PairParamsOf<Real>& to, const PairParams& from) {
  auto each = [&](auto& t, const auto& f) {
    for (int l = 0; l < kWidth; ++l) put_lane(t, l, f);
  };
  normal_params<Law>(to).zip(normal_params<Law>(from), each);
  to.tangential.zip(from.tangential, each);
  to.rolling.zip(from.rolling, each);
}
/// Lane l's parameters from *from[l].
template <class Law>
GRANFLOW_LANES void set_params(PairParamsOf<Real>& to, const PairParams* const (&from)[kWidth]) {
  for (int l = 0; l < kWidth; ++l) {
    auto one = [&](auto& t, const auto& f) { put_lane(t, l, f); };
    normal_params<Law>(to).zip(normal_params<Law>(*from[l]), one);
    to.tangential.zip(from[l]->tangential, one);
    to.rolling.zip(from[l]->rolling, one);
  }
}

/// kWidth touching particle pairs (touching_pair of contact.hpp, lane l the l-th contact).
template <class Law, int D>
GRANFLOW_LANE_KERNEL PairForce<D> pairs(const PairParamsOf<Real>& p, const V<D>& d, Real rs,
                                        const Body<D>& i, const Body<D>& j, Real r_eff, Real m_eff,
                                        Real i_r, double dt, History<D>& h) {
  return touching_pair<Law, D>(p, d, dot(d, d), rs, i, j, r_eff, m_eff, i_r, dt, h);
}

/// kWidth touching particle–wall contacts (touching_wall of contact.hpp).
template <class Law, int D>
GRANFLOW_LANE_KERNEL PairForce<D> walls(const PairParamsOf<Real>& p, const V<D>& n, Real distance,
                                        const V<D>& wall_v, const R<D>& wall_w, const Body<D>& i,
                                        Real m, Real i_r, double dt, History<D>& h) {
  return touching_wall<Law, D>(p, n, distance, wall_v, wall_w, i, m, i_r, dt, h);
}

#undef GRANFLOW_LANES
#undef GRANFLOW_LANE_KERNEL

}  // namespace granflow::dem::GRANFLOW_LANE_NAMESPACE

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
  // The comparisons and selects of the lane target (see contact/number.hpp), inlined like
  // sqrt. A comparison gives a vector of `long`, Mask is of `long long`: either is taken.
  template <class B>
  [[gnu::target(GRANFLOW_LANE_TARGET)]] static inline auto gt(Real a, B b) {
    return a > b;
  }
  template <class B>
  [[gnu::target(GRANFLOW_LANE_TARGET)]] static inline auto lt(Real a, B b) {
    return a < b;
  }
  template <class B>
  [[gnu::target(GRANFLOW_LANE_TARGET)]] static inline auto le(Real a, B b) {
    return a <= b;
  }
  template <class M>
  [[gnu::target(GRANFLOW_LANE_TARGET)]] static inline M either(M a, M b) {
    return a | b;
  }
  template <class M, class V>
  [[gnu::target(GRANFLOW_LANE_TARGET)]] static inline V select(const M& m, const V& a, const V& b) {
    if constexpr (std::is_same_v<V, Real>) {
      return m ? a : b;
    } else {
      V r;
      for (std::size_t k = 0; k < sizeof(V) / sizeof(Real); ++k) r[k] = m ? a[k] : b[k];
      return r;
    }
  }
  /// Both sides computed, then selected lane by lane: a branch per lane is no option.
  template <class M, class A, class B>
  GRANFLOW_DEM_INLINE static auto choose(const M& m, A&& a, B&& b) {
    const auto x = a();
    const auto y = b();
    return select(m, x, y);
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

/// The lane values of doubles (or of bools, as masks), built in a register (not lane by lane
/// in memory, which a vector load right after would wait for).
template <class... V>
GRANFLOW_DEM_INLINE Real lanes_of(Real, V... v) {
  return Real{v...};
}
template <class... V>
GRANFLOW_DEM_INLINE Mask lanes_of(Mask, V... v) {
  return Mask{(v ? -1LL : 0LL)...};
}

/// The lane parameters of law `Law` with Mindlin and EPSD: from[l] in lane l.
template <class Law, std::size_t... L>
GRANFLOW_LANES void set_params(PairParamsOf<Real>& to, const PairParams* const (&from)[kWidth],
                               std::index_sequence<L...>) {
  auto gather = [](auto& t, const auto&... f) { t = lanes_of(t, f...); };
  normal_params<Law>(to).zip(gather, normal_params<Law>(*from[L])...);
  to.tangential.zip(gather, from[L]->tangential...);
  to.rolling.zip(gather, from[L]->rolling...);
}
template <class Law>
GRANFLOW_LANES void set_params(PairParamsOf<Real>& to, const PairParams* const (&from)[kWidth]) {
  set_params<Law>(to, from, std::make_index_sequence<kWidth>{});
}
/// A double (or a bool, as a mask) in every lane.
GRANFLOW_DEM_INLINE Real same_lanes(Real, double v) {
  Real r;
  for (int l = 0; l < kWidth; ++l) r[l] = v;
  return r;
}
GRANFLOW_DEM_INLINE Mask same_lanes(Mask, bool v) {
  Mask m;
  for (int l = 0; l < kWidth; ++l) m[l] = v ? -1LL : 0LL;
  return m;
}
/// The same PairParams in every lane.
template <class Law>
GRANFLOW_LANES void set_params(PairParamsOf<Real>& to, const PairParams& from) {
  auto each = [](auto& t, const auto& f) { t = same_lanes(t, f); };
  normal_params<Law>(to).zip(each, normal_params<Law>(from));
  to.tangential.zip(each, from.tangential);
  to.rolling.zip(each, from.rolling);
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

// Micro-benchmarks of the DEM pair force (PHYSICS.md §1), through the public contact-law API
// (dem/contact/contact.hpp: resolve_contact<HertzNormal, D>, the parameters from
// make_pair_params):
//   BM_ResolveContact   Hertz normal + Mindlin tangential with history + EPSD rolling of one
//                       contact, on precomputed geometry (n, δ, v_rel, ω_rel) cycling over
//                       4096 contacts: the law alone;
//   BM_PairForceLoop    a half-list pair loop as in a DEM step: contact geometry from x, R,
//                       then the same law, then forces and torques scattered to both particles
//                       (PHYSICS.md §1 Contact geometry; lever arms −R_i n, +R_j n). The list
//                       holds the touching pairs of a jittered lattice (bench_lattice.hpp with
//                       radii scaled to overlap), N = 1e4 and 1e5.
// items_per_second = pair-force evaluations per second. DemSystem's own pair loop is private;
// its cost inside a step is in build/scaling and build/micro_neighbor.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "bench_lattice.hpp"
#include "granflow/dem/contact/contact.hpp"
#include "granflow/dem/dem_system.hpp"
#include "granflow/dem/particles.hpp"
#include "granflow/dem/restitution.hpp"
#include "granflow/neighbor/cell_grid.hpp"

using namespace granflow;
using namespace granflow::dem;

namespace {

constexpr double kDt = 1.25e-5;  // the paper's Δt

PairParams paper_params() {
  const Material al{5.84e6, 0.3, 2700};
  ContactSettings c;
  c.friction = 0.4;
  c.rolling_friction = 0.05;
  c.rolling_damping = 0.3;
  c.beta = beta_from_restitution(0.12, "exact");
  return make_pair_params(al, al, c);
}

template <int D>
Rot<D> random_rot(std::uint64_t& s, double scale) {
  if constexpr (D == 2)
    return scale * (bench::unit_random(s) - 0.5);
  else
    return Vec3{{scale * (bench::unit_random(s) - 0.5), scale * (bench::unit_random(s) - 0.5),
                 scale * (bench::unit_random(s) - 0.5)}};
}

template <int D>
Vec<D> random_vec(std::uint64_t& s, double scale) {
  Vec<D> v{};
  for (int k = 0; k < D; ++k) v[k] = scale * (bench::unit_random(s) - 0.5);
  return v;
}

/// Particles of the lattice with radii scaled up so that lattice neighbours overlap by up to
/// ~8 % of the radius, random v (±0.05 m/s) and ω (±5 rad/s), and the half list of touching
/// pairs.
template <int D>
struct ContactScene {
  std::vector<Vec<D>> x, v, f;
  std::vector<Rot<D>> w, t;
  std::vector<double> r, m, inv_roll;
  std::vector<std::uint32_t> pi, pj;
  std::vector<ContactHistory<D>> hist;
};

template <int D>
ContactScene<D> contact_scene(std::size_t n) {
  ContactScene<D> s;
  const auto set = bench::lattice_set<D>(n);
  s.x = set.x;
  std::uint64_t seed = 7;
  for (std::size_t i = 0; i < n; ++i) {
    s.r.push_back(1.0e-3 + 0.03e-3 * bench::unit_random(seed));
    double m, inertia;
    mass_and_inertia<D>(s.r.back(), 2700.0, 0.05, m, inertia);
    s.m.push_back(m);
    s.inv_roll.push_back(1.0 / (inertia + m * s.r.back() * s.r.back()));
    s.v.push_back(random_vec<D>(seed, 0.1));
    s.w.push_back(random_rot<D>(seed, 10.0));
  }
  s.f.assign(n, Vec<D>{});
  s.t.assign(n, Rot<D>{});
  CellGrid<D> grid;
  grid.build(s.x, 2.1e-3);
  for (std::size_t i = 0; i < n; ++i)
    grid.for_each_near(s.x[i], [&](std::uint32_t j) {
      if (j <= i) return;
      const double rs = s.r[i] + s.r[j];
      if (norm2(s.x[i] - s.x[j]) < rs * rs) {
        s.pi.push_back(static_cast<std::uint32_t>(i));
        s.pj.push_back(j);
      }
    });
  s.hist.assign(s.pi.size(), ContactHistory<D>{});
  return s;
}

template <int D>
void BM_ResolveContact(benchmark::State& state) {
  const PairParams pp = paper_params();
  constexpr std::size_t kContacts = 4096;
  std::uint64_t seed = 99;
  struct Geometry {
    Vec<D> n, vrel;
    Rot<D> wrel;
    double delta, r_eff, m_eff, i_r;
  };
  std::vector<Geometry> g(kContacts);
  std::vector<ContactHistory<D>> hist(kContacts);
  double m, inertia;
  mass_and_inertia<D>(1.0e-3, 2700.0, 0.05, m, inertia);
  for (auto& c : g) {
    c.n = random_vec<D>(seed, 1.0);
    c.n = c.n * (1.0 / norm(c.n));
    c.vrel = random_vec<D>(seed, 0.2);
    c.wrel = random_rot<D>(seed, 20.0);
    c.delta = 1e-6 + 1e-4 * bench::unit_random(seed);  // up to 5 % of d
    c.r_eff = 0.5e-3;
    c.m_eff = 0.5 * m;
    c.i_r = 0.5 / (1.0 / (inertia + m * 1e-6));
  }
  Vec<D> sum{};
  std::size_t k = 0;
  for (auto _ : state) {
    const Geometry& c = g[k];
    const ContactForce<D> f = resolve_contact<HertzNormal, D>(
        pp, c.n, c.delta, c.vrel, c.wrel, c.r_eff, c.m_eff, c.i_r, kDt, hist[k]);
    sum += f.force;
    k = (k + 1) & (kContacts - 1);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}

template <int D>
void BM_PairForceLoop(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto s = contact_scene<D>(n);
  const PairParams pp = paper_params();
  const std::size_t pairs = s.pi.size();
  for (auto _ : state) {
    for (std::size_t k = 0; k < pairs; ++k) {
      const std::uint32_t i = s.pi[k], j = s.pj[k];
      // PHYSICS.md §1 Contact geometry: n from j to i, δ = R_i + R_j − |x_i − x_j|.
      const Vec<D> d = s.x[i] - s.x[j];
      const double r2 = norm2(d);
      const double rs = s.r[i] + s.r[j];
      if (r2 >= rs * rs) {
        s.hist[k] = ContactHistory<D>{};
        continue;
      }
      const double dist = std::sqrt(r2);
      const Vec<D> nrm = d * (1.0 / dist);
      const double ri = s.r[i], rj = s.r[j];
      const Vec<D> vrel = s.v[i] - s.v[j] - cross(ri * s.w[i] + rj * s.w[j], nrm);
      const Rot<D> wrel = s.w[i] - s.w[j];
      const ContactForce<D> c = resolve_contact<HertzNormal, D>(
          pp, nrm, rs - dist, vrel, wrel, ri * rj / rs, s.m[i] * s.m[j] / (s.m[i] + s.m[j]),
          1.0 / (s.inv_roll[i] + s.inv_roll[j]), kDt, s.hist[k]);
      const Rot<D> nxft = cross(nrm, c.ft);
      s.f[i] += c.force;
      s.f[j] -= c.force;
      s.t[i] += -ri * nxft + c.roll;
      s.t[j] += -rj * nxft - c.roll;
    }
    benchmark::DoNotOptimize(s.f.data());
    benchmark::DoNotOptimize(s.t.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pairs));
  state.counters["contacts_per_particle"] =
      2.0 * static_cast<double>(pairs) / static_cast<double>(n);
}

}  // namespace

BENCHMARK(BM_ResolveContact<2>);
BENCHMARK(BM_ResolveContact<3>);
BENCHMARK(BM_PairForceLoop<2>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PairForceLoop<3>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

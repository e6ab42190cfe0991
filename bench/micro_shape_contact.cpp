// Micro-benchmarks of the shaped grains' contact solve (docs/dem.md Shaped grains,
// dem/shape/superellipse_contact.hpp) beside the sphere geometry it replaces:
//   BM_SphereGeometry        d = x_i − x_j, |d|, n, δ for a pair of disks (the disk kernel's
//                            geometry);
//   BM_SectionContact/n/warm the midway-point solve of two superellipse sections of blockiness n
//                            (2: circles; 20: the paper's rods) at overlaps of 0.1–5 %, from the
//                            centre line (warm = 0) or from the solves of the same pair one
//                            and two paper time steps earlier (warm = 1, as in a run);
//   BM_GrainContact/shape/warm the 3D midway-point solve (dem/shape/superquadric_contact.hpp) of
//                            two rods of the 3D collapse (shape 0: the paper's rod read
//                            literally, n1 = 2, n2 = 20; 1: the circular rod, n1 = 20, n2 = 2;
//                            diameters 1.6 and 3 mm, length 50 mm) lying side by side as in the
//                            slab (axes along z, tilted by up to 0.05 rad) at overlaps of
//                            0.1–5 %, cold (warm = 0) or warm (warm = 1) as above.
// Counters: iterations = Newton iterations per solve, fallbacks per solve.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "granflow/dem/shape/superellipse_contact.hpp"
#include "granflow/dem/shape/superquadric_contact.hpp"

using namespace granflow;
using namespace granflow::dem;

namespace {

struct Pair {
  Superellipse a, b;
  Vec2 xi, xj;
  double ti, tj;
};

/// Pairs in random placements, j at an overlap of 0.1–5 % of the distance of first touch (found
/// by bisection on the distance along a random direction).
std::vector<Pair> pairs(double n, std::size_t count) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Pair> out;
  while (out.size() < count) {
    Pair p{Superellipse::make(8e-4, 8e-4, n),
           Superellipse::make(1.5e-3, 1.5e-3, n),
           Vec2{},
           Vec2{},
           2 * M_PI * u(rng),
           2 * M_PI * u(rng)};
    const double phi = 2 * M_PI * u(rng);
    const Vec2 e{{std::cos(phi), std::sin(phi)}};
    double lo = 0.5 * (p.a.a + p.b.a), hi = p.a.rb + p.b.rb;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      p.xj = mid * e;
      const bool touch = section_pair_contact({&p.a, p.xi, p.ti}, {&p.b, p.xj, p.tj}).touching;
      (touch ? lo : hi) = mid;
    }
    p.xj = lo * (1.0 - 0.001 - 0.049 * u(rng)) * e;
    out.push_back(p);
  }
  return out;
}

void BM_SphereGeometry(benchmark::State& state) {
  const auto ps = pairs(2.0, 4096);
  std::size_t k = 0;
  double sum = 0.0;
  for (auto _ : state) {
    const Pair& p = ps[k++ & 4095];
    const Vec2 d = p.xi - p.xj;
    const double dist = std::sqrt(norm2(d));
    const Vec2 n = d * (1.0 / dist);
    sum += p.a.a + p.b.a - dist + n[0];
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations());
}

/// Newton iterations and fallbacks per solve, as the benchmark's counters.
struct SolveTally {
  double iterations = 0.0, fallbacks = 0.0, solves = 0.0;
  template <class Contact>
  void add(const Contact& c) {
    iterations += c.iterations;
    fallbacks += c.fallback ? 1.0 : 0.0;
    solves += 1.0;
  }
  void report(benchmark::State& state) const {
    state.SetItemsProcessed(state.iterations());
    state.counters["iterations"] = iterations / solves;
    state.counters["fallbacks"] = fallbacks / solves;
  }
};

void BM_SectionContact(benchmark::State& state) {
  const double n = static_cast<double>(state.range(0));
  const bool warm = state.range(1) != 0;
  const auto ps = pairs(n, 1024);
  // Warm starts as a run leaves them: the same pair solved two and one steps of 1.25e-5 s
  // earlier at a relative speed of 0.1 m/s and a spin of 10 rad/s.
  std::vector<WarmStart> starts(ps.size(), WarmStart{});
  if (warm)
    for (std::size_t k = 0; k < ps.size(); ++k) {
      const Pair& p = ps[k];
      for (int back = 2; back >= 1; --back)
        section_pair_contact({&p.a, p.xi, p.ti - back * 1.25e-4},
                             {&p.b, p.xj + Vec2{{back * 1.25e-6, 0.0}}, p.tj}, &starts[k]);
    }
  std::size_t k = 0;
  SolveTally tally;
  for (auto _ : state) {
    const std::size_t q = k++ & 1023;
    const Pair& p = ps[q];
    WarmStart w = starts[q];
    const SectionContact c =
        section_pair_contact({&p.a, p.xi, p.ti}, {&p.b, p.xj, p.tj}, warm ? &w : nullptr);
    benchmark::DoNotOptimize(c);
    tally.add(c);
  }
  tally.report(state);
}

struct GrainPair {
  Superquadric a, b;
  PlacedGrain i{nullptr, {}, {}}, j{nullptr, {}, {}};
};

/// Rod pairs side by side as in the slab: axes along z tilted by up to 0.05 rad about a random
/// horizontal axis, centres a random direction apart in x–y (and up to 1 mm in z), j at an
/// overlap of 0.1–5 % of the distance of first touch (superquadric_touching_scale). The pairs live
/// in a vector that is not resized afterwards: PlacedGrain points at the shapes.
std::vector<GrainPair> grain_pairs(bool circular, std::size_t count) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double n1 = circular ? 20.0 : 2.0, n2 = circular ? 2.0 : 20.0;
  std::vector<GrainPair> out(count);
  auto tilted = [&] {
    const double psi = 2 * M_PI * u(rng);
    const Quaternion spin = Quaternion::about_axis(2, 2 * M_PI * u(rng));
    const Vec3 axis{{std::cos(psi), std::sin(psi), 0.0}};
    return Quaternion::from_axis_angle(axis, 0.05 * u(rng)) * spin;
  };
  for (GrainPair& p : out) {
    p.a = Superquadric::make(8e-4, 8e-4, 25e-3, n1, n2);
    p.b = Superquadric::make(1.5e-3, 1.5e-3, 25e-3, n1, n2);
    const double phi = 2 * M_PI * u(rng);
    const Vec3 e{{std::cos(phi), std::sin(phi), 1e-3 * (2.0 * u(rng) - 1.0)}};
    p.i = PlacedGrain{&p.a, Vec3{}, tilted()};
    p.j = PlacedGrain{&p.b, e, tilted()};
    const double k1 = superquadric_touching_scale(p.i, p.j);
    p.j.centre = e * ((1.0 - 0.001 - 0.049 * u(rng)) / k1);
  }
  return out;
}

void BM_GrainContact(benchmark::State& state) {
  const bool circular = state.range(0) != 0;
  const bool warm = state.range(1) != 0;
  const auto ps = grain_pairs(circular, 256);
  // Warm starts as in BM_SectionContact: two and one steps of 1.25e-5 s earlier at 0.1 m/s and
  // 10 rad/s.
  std::vector<WarmStart> starts(ps.size(), WarmStart{});
  if (warm)
    for (std::size_t k = 0; k < ps.size(); ++k)
      for (int back = 2; back >= 1; --back) {
        PlacedGrain i = ps[k].i, j = ps[k].j;
        i.orientation = i.orientation * Quaternion::about_axis(0, -back * 1.25e-4);
        j.centre += Vec3{{back * 1.25e-6, 0.0, 0.0}};
        superquadric_pair_contact(i, j, &starts[k]);
      }
  std::size_t k = 0;
  SolveTally tally;
  for (auto _ : state) {
    const std::size_t q = k++ & 255;
    WarmStart w = starts[q];
    const GrainContact c = superquadric_pair_contact(ps[q].i, ps[q].j, warm ? &w : nullptr);
    benchmark::DoNotOptimize(c);
    tally.add(c);
  }
  tally.report(state);
}

}  // namespace

BENCHMARK(BM_SphereGeometry);
BENCHMARK(BM_SectionContact)->Args({2, 0})->Args({2, 1})->Args({20, 0})->Args({20, 1});
BENCHMARK(BM_GrainContact)->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1});
BENCHMARK_MAIN();

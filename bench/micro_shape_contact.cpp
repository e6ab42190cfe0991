// Micro-benchmarks of the shaped grains' contact solve (docs/dem.md Shaped grains,
// dem/shape/superellipse_contact.hpp) beside the sphere geometry it replaces:
//   BM_SphereGeometry        d = x_i − x_j, |d|, n, δ for a pair of disks (the disk kernel's
//                            geometry);
//   BM_SectionContact/n/warm the midway-point solve of two superellipse sections of blockiness n
//                            (2: circles; 20: the paper's rods) at overlaps of 0.1–5 %, from the
//                            centre line (warm = 0) or from the solve of the same pair one
//                            paper time step earlier (warm = 1, as in a run).
// Counters: iterations = Newton iterations per solve, fallbacks per solve.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "granflow/dem/shape/superellipse_contact.hpp"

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

void BM_SectionContact(benchmark::State& state) {
  const double n = static_cast<double>(state.range(0));
  const bool warm = state.range(1) != 0;
  const auto ps = pairs(n, 1024);
  // Warm starts from the same pair one step of 1.25e-5 s earlier at a relative speed of 0.1 m/s
  // and a spin of 10 rad/s.
  std::vector<std::array<double, 3>> starts(ps.size(), {0.0, 0.0, 0.0});
  if (warm)
    for (std::size_t k = 0; k < ps.size(); ++k) {
      const Pair& p = ps[k];
      section_pair_contact({&p.a, p.xi, p.ti - 1.25e-4}, {&p.b, p.xj + Vec2{{1.25e-6, 0.0}}, p.tj},
                           &starts[k]);
    }
  std::size_t k = 0;
  double iterations = 0.0, fallbacks = 0.0, solves = 0.0;
  for (auto _ : state) {
    const std::size_t q = k++ & 1023;
    const Pair& p = ps[q];
    std::array<double, 3> w = starts[q];
    const SectionContact c =
        section_pair_contact({&p.a, p.xi, p.ti}, {&p.b, p.xj, p.tj}, warm ? &w : nullptr);
    benchmark::DoNotOptimize(c);
    iterations += c.iterations;
    fallbacks += c.fallback ? 1.0 : 0.0;
    solves += 1.0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["iterations"] = iterations / solves;
  state.counters["fallbacks"] = fallbacks / solves;
}

}  // namespace

BENCHMARK(BM_SphereGeometry);
BENCHMARK(BM_SectionContact)->Args({2, 0})->Args({2, 1})->Args({20, 0})->Args({20, 1});
BENCHMARK_MAIN();

// Micro-benchmarks of the SPH kernels (PHYSICS.md §2):
//   BM_SphStep            one SphSolver::step() of the column collapse (bench_sph_collapse.hpp,
//                         the paper's material, ψ = 5° matched) on the N = 1326 (51 across) and
//                         N ≈ 1e5 (447 across) lattices, 1 thread. A step is one kinematics pair
//                         pass (continuity rate, velocity gradient) and one momentum pair pass
//                         (σ/ρ², viscosity, artificial stress) plus the per-particle stress
//                         update: the two pair passes are private to SphSolver, so they are
//                         measured through the public step();
//   BM_DruckerPrager      stress_rate (Jaumann + elastic + plastic flow) at two states and
//                         return_to_yield, as the step does per particle, on 4096 random states
//                         around the yield surface (drucker_prager.hpp, public).
// items_per_second = particles per second.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "bench_lattice.hpp"
#include "bench_sph_collapse.hpp"
#include "granflow/sph/drucker_prager.hpp"
#include "granflow/sph/sph_solver.hpp"

using namespace granflow;
using namespace granflow::sph;

namespace {

void BM_SphStep(benchmark::State& state) {
  const int across = static_cast<int>(state.range(0));
  const auto sim = bench::make_sph_collapse(across, 1);
  SphSolver& s = sph_solver_of(*sim);
  s.step();  // the first pair-list build and first accelerations outside the timing
  const auto rebuilds0 = s.rebuild_count();
  for (auto _ : state) s.step();
  if (s.health_problem()) state.SkipWithError(s.health_problem()->c_str());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.size()));
  state.counters["particles"] = static_cast<double>(s.size());
  state.counters["pairs_per_particle"] =
      static_cast<double>(s.pair_count()) / static_cast<double>(s.size());
  state.counters["rebuilds_per_step"] =
      static_cast<double>(s.rebuild_count() - rebuilds0) / static_cast<double>(state.iterations());
}

void BM_DruckerPrager(benchmark::State& state) {
  const double deg = std::numbers::pi / 180.0;
  const DruckerPrager m = make_drucker_prager(5.84e6, 0.3, 21.9 * deg, 5.0 * deg, 0.0, false,
                                              DilatancyPotential::matched);
  constexpr std::size_t kStates = 4096;
  std::uint64_t seed = 3;
  std::vector<PlaneStress> s0(kStates), out(kStates);
  std::vector<VelocityGradient> l(kStates);
  for (std::size_t k = 0; k < kStates; ++k) {
    // Compressive mean stress of a 0.1 m column (up to ρ g H ≈ 2 kPa), a deviator of up to
    // about twice the yield limit (so about half the states yield), velocity gradients of a
    // collapse (|L| up to ~10 1/s).
    const double p = 2000.0 * bench::unit_random(seed);
    const double q = 1.2 * p * (bench::unit_random(seed) - 0.5);
    s0[k] = {-p + q, -p - q, -p, 0.5 * q * (bench::unit_random(seed) - 0.5)};
    l[k] = {20.0 * (bench::unit_random(seed) - 0.5), 20.0 * (bench::unit_random(seed) - 0.5),
            20.0 * (bench::unit_random(seed) - 0.5), 20.0 * (bench::unit_random(seed) - 0.5)};
  }
  const double dt = 1e-5;
  std::int64_t yielded = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < kStates; ++k) {
      // As the step: rate at σⁿ, midpoint σ, rate there, update, return (PHYSICS.md §2).
      const StressRateResult r0 = stress_rate(m, s0[k], l[k]);
      PlaneStress sh{s0[k].xx + 0.5 * dt * r0.rate.xx, s0[k].yy + 0.5 * dt * r0.rate.yy,
                     s0[k].zz + 0.5 * dt * r0.rate.zz, s0[k].xy + 0.5 * dt * r0.rate.xy};
      const StressRateResult r1 = stress_rate(m, sh, l[k]);
      PlaneStress s1{s0[k].xx + dt * r1.rate.xx, s0[k].yy + dt * r1.rate.yy,
                     s0[k].zz + dt * r1.rate.zz, s0[k].xy + dt * r1.rate.xy};
      const ReturnResult ret = return_to_yield(m, s1);
      yielded += ret.scaled || r1.lambda_dot > 0.0;
      out[k] = s1;
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kStates));
  state.counters["plastic_fraction"] =
      static_cast<double>(yielded) / static_cast<double>(state.iterations() * kStates);
}

}  // namespace

BENCHMARK(BM_SphStep)->ArgName("across")->Arg(51)->Arg(447)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DruckerPrager)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();

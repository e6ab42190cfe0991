// Throughput of the SPH solver on the paper's column collapse (PHYSICS.md §3), the shipped case
// with its defaults: N = 1326 (51 × 26) for 1 s of physical time on 1 and 2 threads, and
// N = 20 000 (200 × 100) and N ≈ 1e5 (447 × 224) for short runs, to show the cost per
// particle-step and the threads' speed-up at scale. Run:
//   build/sph_collapse --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "bench_sph_collapse.hpp"
#include "granflow/sph/scene_builders.hpp"
#include "granflow/sph/sph_solver.hpp"

using namespace granflow::sph;

namespace {

// args: threads, particles across the width, physical time in ms (0: 200 steps)
void BM_SphCollapse(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int across = static_cast<int>(state.range(1));
  const double end_time = state.range(2) * 1e-3;
  std::int64_t steps = 0;
  std::size_t n = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto sim = granflow::bench::make_sph_collapse(across, threads);
    SphSolver& s = granflow::sph_solver_of(*sim);
    n = s.size();
    state.ResumeTiming();
    if (end_time > 0.0)
      while (s.time() < end_time) s.step();
    else
      for (int k = 0; k < 200; ++k) s.step();
    steps = s.step_index();
    benchmark::DoNotOptimize(s.state().x.data());
    if (s.health_problem()) state.SkipWithError(s.health_problem()->c_str());
  }
  state.counters["particles"] = static_cast<double>(n);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(n) * static_cast<double>(steps), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_SphCollapse)
    ->ArgNames({"threads", "across", "ms"})
    ->Args({1, 51, 1000})
    ->Args({2, 51, 1000})
    ->Args({1, 200, 0})
    ->Args({2, 200, 0})
    ->Args({1, 447, 0})
    ->Args({2, 447, 0})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

BENCHMARK_MAIN();

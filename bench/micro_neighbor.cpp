// Micro-benchmarks of the neighbour search (DESIGN: neighbor/cell_grid.hpp, dem/dem_system.hpp):
//   BM_CellGridBuild      CellGrid<D>::build (counting sort into CSR) of N points;
//   BM_VerletListBuild    a half Verlet list in CSR (count pass + fill pass over the 3^D cells,
//                         cut-off R_i + R_j + skin), written here on the public CellGrid API with
//                         the same two-pass algorithm as DemSystem::rebuild (which is private);
//   BM_DemStepRebuild     DemSystem<D>::step() with a list rebuild forced every step, minus
//   BM_DemStepNoRebuild   the same step without one: the engine's own rebuild cost (history carry
//                         by partner id and the grid included), through the public API.
// Points: bench_lattice.hpp (jittered hex / FCC lattice, 6 / 12 neighbours per particle).
// Counters: items_per_second = particles per second.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "bench_lattice.hpp"
#include "granflow/dem/dem_system.hpp"
#include "granflow/dem/restitution.hpp"
#include "granflow/neighbor/cell_grid.hpp"

using namespace granflow;

namespace {

template <int D>
void BM_CellGridBuild(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto set = bench::lattice_set<D>(n);
  CellGrid<D> grid;
  const double cell = 2.0 * bench::kLatticeMaxRadius + bench::kLatticeSkin;
  for (auto _ : state) {
    grid.build(set.x, cell);
    benchmark::DoNotOptimize(grid.points_in_cell_order().data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["cells"] = static_cast<double>(grid.cell_count());
}

template <int D>
void BM_VerletListBuild(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto set = bench::lattice_set<D>(n);
  const double skin = bench::kLatticeSkin;
  CellGrid<D> grid;
  std::vector<std::uint32_t> offsets(n + 1), nbr;
  for (auto _ : state) {
    grid.build(set.x, 2.0 * bench::kLatticeMaxRadius + skin);
    // Pass 1: count the half-list neighbours (j > i) within R_i + R_j + skin.
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t c = 0;
      const Vec<D> xi = set.x[i];
      const double ri = set.r[i];
      grid.for_each_near(xi, [&](std::uint32_t j) {
        if (j <= i) return;
        const double cut = ri + set.r[j] + skin;
        if (norm2(xi - set.x[j]) < cut * cut) ++c;
      });
      offsets[i + 1] = c;
    }
    offsets[0] = 0;
    for (std::size_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
    nbr.resize(offsets[n]);
    // Pass 2: fill.
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t k = offsets[i];
      const Vec<D> xi = set.x[i];
      const double ri = set.r[i];
      grid.for_each_near(xi, [&](std::uint32_t j) {
        if (j <= i) return;
        const double cut = ri + set.r[j] + skin;
        if (norm2(xi - set.x[j]) < cut * cut) nbr[k++] = j;
      });
    }
    benchmark::DoNotOptimize(nbr.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["pairs_per_particle"] = static_cast<double>(nbr.size()) / static_cast<double>(n);
}

/// The lattice as a DemSystem (paper material, Δt, no gravity so nothing moves much).
template <int D>
dem::DemSystem<D> lattice_system(std::size_t n) {
  using namespace dem;
  DemSettings<D> s;
  s.time_step = 1.25e-5;
  s.skin = bench::kLatticeSkin;
  s.threads = 1;
  s.reorder_interval = 0;  // the rebuild alone, no reordering
  DemSystem<D> sys(s);
  const Material al{5.84e6, 0.3, 2700};
  ContactSettings c;
  c.friction = 0.4;
  c.rolling_friction = 0.05;
  c.beta = beta_from_restitution(0.12, "exact");
  sys.add_material(al);
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, al, c);
  const auto set = bench::lattice_set<D>(n);
  for (std::size_t i = 0; i < n; ++i) sys.add_particle(set.x[i], set.r[i], 0);
  sys.step();  // first build
  return sys;
}

template <int D, bool kRebuild>
void BM_DemStep(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto sys = lattice_system<D>(n);
  const auto builds0 = sys.list_builds();
  for (auto _ : state) {
    if (kRebuild) sys.force_rebuild(false);
    sys.step();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["rebuilds_per_step"] =
      static_cast<double>(sys.list_builds() - builds0) / static_cast<double>(state.iterations());
}

void BM_DemStepRebuild2(benchmark::State& s) {
  BM_DemStep<2, true>(s);
}
void BM_DemStepNoRebuild2(benchmark::State& s) {
  BM_DemStep<2, false>(s);
}
void BM_DemStepRebuild3(benchmark::State& s) {
  BM_DemStep<3, true>(s);
}
void BM_DemStepNoRebuild3(benchmark::State& s) {
  BM_DemStep<3, false>(s);
}

}  // namespace

BENCHMARK(BM_CellGridBuild<2>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CellGridBuild<3>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VerletListBuild<2>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VerletListBuild<3>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DemStepRebuild2)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DemStepNoRebuild2)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DemStepRebuild3)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DemStepNoRebuild3)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

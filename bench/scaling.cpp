// Cost slope and thread speed-up, one configuration per process (so scripts/bench can time each
// under /usr/bin/time and read its peak memory): a settled bed of the paper's bidisperse mixture
// (DEM, 2D disks or 3D spheres, PHYSICS.md §1, §3), or the SPH column collapse at a given
// resolution (PHYSICS.md §2). Prints one JSON line with wall and CPU seconds of the stepping
// loop only (settling and set-up excluded).
//
//   scaling dem DIM N THREADS STEPS [half|full]   a bed of N particles, STEPS steps of 1.25e-5 s
//   scaling sph ACROSS THREADS STEPS              the collapse, ACROSS particles across 0.2 m
//
// Beds up to N = 3e4 are settled once and cached in $GRANFLOW_SCALING_CACHE (default
// /tmp/granflow_scaling_cache). Larger N (a multiple of 1e4) tiles the settled 1e4 bed
// (bench_bed.hpp tiled_bed: N/1e4 tiles in a row in 2D, a kx × kz patch in 3D), so that the
// series reaches 1e6 in minutes; the contacts per particle are printed to show the beds are
// alike. One untimed step (the first list build) precedes the timed steps. Peak memory: the
// process's getrusage ru_maxrss.
//
// Under mpirun the DEM bed runs by bricks (parallel/dem_domain.hpp), as `granflow run` does: a
// tiled bed is built by bricks (the cuts from a sweep over the tiles' positions, then each rank
// adds only its brick's particles), a settled one whole on every rank, which keeps its share. Wall
// seconds are the slowest rank's, CPU seconds the sum over the ranks, the peak memory the largest
// rank's times the ranks.
#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>

#include "bench_bed.hpp"
#include "bench_sph_collapse.hpp"
#include "granflow/core/binary_io.hpp"
#include "granflow/dem/dem_system.hpp"
#include "granflow/dem/packing.hpp"
#include "granflow/dem/restitution.hpp"
#include "granflow/parallel/mpi_session.hpp"
#include "granflow/sph/scene_builders.hpp"
#include "granflow/sph/sph_solver.hpp"
#if GRANFLOW_HAS_MPI
#include <mpi.h>

#include "granflow/parallel/dem_domain.hpp"
#endif

using namespace granflow;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;  // Linux: kilobytes
}

struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu = cpu_seconds();
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
  }
  double cpu_s() const { return cpu_seconds() - cpu; }
};

/// v summed (`sum`) or its largest value over the ranks (v itself without MPI).
double over_ranks(double v, [[maybe_unused]] bool sum) {
#if GRANFLOW_HAS_MPI
  if (parallel::mpi_size() > 1)
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, sum ? MPI_SUM : MPI_MAX, MPI_COMM_WORLD);
#endif
  return v;
}

void print(const char* method, int dim, std::size_t n, int threads, long long steps, const Timer& t,
           double settle_s, const std::string& extra) {
  const double wall = over_ranks(t.wall_s(), false), cpu = over_ranks(t.cpu_s(), true);
  const double rss = over_ranks(peak_rss_bytes(), false) * parallel::mpi_size();
  const double ps = static_cast<double>(n) * static_cast<double>(steps);
  std::printf(
      "{\"method\":\"%s\",\"dimension\":%d,\"particles\":%zu,\"threads\":%d,\"ranks\":%d,"
      "\"steps\":%lld,\"wall_seconds\":%.6g,\"cpu_seconds\":%.6g,"
      "\"particle_steps_per_second\":%.6g,\"particle_steps_per_cpu_second\":%.6g,"
      "\"seconds_per_particle_step\":%.6g,\"peak_rss_bytes_per_particle\":%.6g,"
      "\"setup_seconds\":%.4g%s}\n",
      method, dim, n, threads, parallel::mpi_size(), steps, wall, cpu, ps / wall, ps / cpu,
      wall / ps, rss / static_cast<double>(n), settle_s, extra.c_str());
}

constexpr std::size_t kTile = 10000;        // the settled bed tiled for large N
constexpr std::size_t kMaxSettled = 30000;  // largest bed settled on its own

/// Tiles of kTile for n particles: kx × kz (kz = 1 in 2D; in 3D the most square factor pair).
template <int D>
void tiles(std::size_t n, int& kx, int& kz) {
  const auto k = static_cast<int>(n / kTile);
  kx = k;
  kz = 1;
  if constexpr (D == 3)
    for (int a = static_cast<int>(std::sqrt(static_cast<double>(k))); a >= 1; --a)
      if (k % a == 0) {
        kz = a;
        kx = k / a;
        break;
      }
}

template <int D>
dem::DemSystem<D> settled_bed(std::size_t n, int threads, dem::ListMode list);

template <int D>
int run_dem(std::size_t n, int threads, long long steps, dem::ListMode list) {
  const Timer setup;
  const bool ranks = parallel::mpi_size() > 1;
  int kx = 0, kz = 0;
  std::unique_ptr<dem::DemSystem<D>> tile;
  if (n > kMaxSettled) {
    if (n % kTile != 0) {
      std::fprintf(stderr, "scaling: N above %zu must be a multiple of %zu\n", kMaxSettled, kTile);
      std::exit(2);
    }
    tiles<D>(n, kx, kz);
    tile = std::make_unique<dem::DemSystem<D>>(settled_bed<D>(kTile, threads, list));
  }
#if GRANFLOW_HAS_MPI
  std::unique_ptr<parallel::DemDomain<D>> domain;
  if (ranks && tile) {
    // By bricks: the cuts from the tiles' positions, then each rank builds its brick alone.
    const double side = bench::bed_side<D>(kTile);
    const auto like = bench::bed_system<D>(kx * side, kz * side, list, threads);
    domain = std::make_unique<parallel::DemDomain<D>>(
        MPI_COMM_WORLD, like, [&](const std::function<void(const Vec<D>&, double)>& f) {
          bench::for_each_tiled(
              *tile, kTile, kx, kz,
              [&](const Vec<D>& x, double r, const Vec<D>&, const Rot<D>&) { f(x, r); });
        });
  }
#endif
  dem::DemSystem<D> sys = [&] {
    if (!tile) return settled_bed<D>(n, threads, list);
#if GRANFLOW_HAS_MPI
    if (domain)
      return bench::tiled_bed<D>(*tile, kTile, kx, kz, list, threads,
                                 [&](const Vec<D>& x) { return domain->owns(x); });
#endif
    return bench::tiled_bed<D>(*tile, kTile, kx, kz, list, threads);
  }();
  tile.reset();
#if GRANFLOW_HAS_MPI
  if (domain) {
    domain->adopt_brick(sys);
  } else if (ranks) {
    domain = std::make_unique<parallel::DemDomain<D>>(MPI_COMM_WORLD, sys);
    domain->distribute(sys);
  }
  if (domain) sys.set_domain_link(domain.get());
#endif
  (void)ranks;
  sys.step();  // untimed: the first list build (and reorder)
  const double setup_s = over_ranks(setup.wall_s(), false);
  const auto builds0 = sys.list_builds();
#if GRANFLOW_HAS_MPI
  if (domain) MPI_Barrier(MPI_COMM_WORLD);
#endif
  const Timer t;
  for (long long k = 0; k < steps; ++k) sys.step();
  // On ranks, a pair across a brick face is counted on both of its ranks.
  const double contacts = over_ranks(static_cast<double>(sys.contact_stats().contacts), true);
  char extra[200];
  std::snprintf(extra, sizeof extra,
                ",\"list\":\"%s\",\"list_builds\":%lld,\"contacts_per_particle\":%.4g,"
                "\"tiled\":%s",
                list == dem::ListMode::Half ? "half" : "full",
                static_cast<long long>(sys.list_builds() - builds0),
                2.0 * contacts / static_cast<double>(n), n > kMaxSettled ? "true" : "false");
  print("dem", D, n, threads, steps, t, setup_s, extra);
#if GRANFLOW_HAS_MPI
  if (domain) sys.set_domain_link(nullptr);
#endif
  return 0;
}

/// The settled bed of n particles, from the cache or settled now (and cached).
template <int D>
dem::DemSystem<D> settled_bed(std::size_t n, int threads, dem::ListMode list) {
  auto sys = bench::bed<D>(n, list, threads);
  const char* env = std::getenv("GRANFLOW_SCALING_CACHE");
  const std::filesystem::path dir = env ? env : "/tmp/granflow_scaling_cache";
  std::filesystem::create_directories(dir);
  const auto file = dir / ("bed_" + std::to_string(D) + "d_" + std::to_string(n) + ".bin");
  if (std::ifstream in{file, std::ios::binary}) {
    BinaryReader r(in);
    sys.load_state(r);
    sys.force_rebuild(true);
  } else {
    dem::SettleSettings st;
    st.damping = 10.0;  // preparation only
    st.max_time = 0.4;
    st.rest_speed = 0.05;
    settle(sys, st);
    sys.reset_clock();
    std::ostringstream buf;
    BinaryWriter w(buf);
    sys.save_state(w);
    // Every rank settles the same bed; one writes it, whole, under its final name.
    if (parallel::mpi_rank() == 0) {
      const auto part = file.string() + ".part";
      std::ofstream(part, std::ios::binary) << buf.str();
      std::filesystem::rename(part, file);
    }
  }
  return sys;
}

int run_sph(int across, int threads, long long steps) {
  using namespace sph;
  const Timer setup;
  const auto sim = bench::make_sph_collapse(across, threads);
  SphSolver& s = sph_solver_of(*sim);
  s.step();  // untimed: the first pair-list build
  const double setup_s = setup.wall_s();
  const Timer t;
  for (long long k = 0; k < steps; ++k) s.step();
  print("sph", 2, s.size(), threads, steps, t, setup_s, "");
  return s.health_problem() ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const parallel::MpiSession mpi(argc, argv);  // only under an MPI launcher
  const std::string what = argc > 1 ? argv[1] : "";
  if (what == "dem" && argc >= 6) {
    const int dim = std::atoi(argv[2]);
    const auto n = static_cast<std::size_t>(std::atoll(argv[3]));
    const int threads = std::atoi(argv[4]);
    const long long steps = std::atoll(argv[5]);
    const auto list =
        argc > 6 && std::string(argv[6]) == "full" ? dem::ListMode::Full : dem::ListMode::Half;
    omp_set_num_threads(threads);
    return dim == 3 ? run_dem<3>(n, threads, steps, list) : run_dem<2>(n, threads, steps, list);
  }
  if (what == "sph" && argc >= 5) {
    if (parallel::mpi_size() > 1) {
      std::fprintf(stderr, "scaling: the SPH series runs on one rank\n");
      return 2;
    }
    omp_set_num_threads(std::atoi(argv[3]));
    return run_sph(std::atoi(argv[2]), std::atoi(argv[3]), std::atoll(argv[4]));
  }
  std::fprintf(stderr,
               "usage: scaling dem DIM N THREADS STEPS [half|full]\n"
               "       scaling sph ACROSS THREADS STEPS\n");
  return 2;
}

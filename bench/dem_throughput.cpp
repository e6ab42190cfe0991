// DEM throughput: a bed of the paper's bidisperse mixture (1.6 / 3.0 mm, 3:2 by mass,
// E = 5.84 MPa, Δt = 1.25e-5 s), N = 1e4 and 1e5 disks and spheres, 1 and 2 threads, half
// and full lists: particle-steps per second, list rebuilds, memory per particle. Then the
// paper's 2D column collapse (N ≈ 6000 rods, 1 s of flow) through make_dem_simulation.
//
//   dem_throughput            all of it
//   dem_throughput bed        the beds only        dem_throughput collapse   the collapse only
//   dem_throughput quick      N = 1e4 beds only (a smoke run)
//   dem_throughput collapse 4000 1   the first 4000 steps, one thread only (2: two only)
// A plain main() printing a table (no Google Benchmark fixtures: each case runs once, long).
#include <omp.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "bench_bed.hpp"
#include "granflow/cases/dem_case.hpp"
#include "granflow/cases/parameter_table.hpp"
#include "granflow/dem/dem_simulation.hpp"
#include "granflow/dem/packing.hpp"
#include "granflow/dem/restitution.hpp"

using namespace granflow;
using namespace granflow::dem;

namespace {

/// CPU seconds of the whole process (all threads): with a shared, oversubscribed machine the
/// wall time mostly measures the other jobs.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

/// The settled bed, cached in /tmp so that repeated benchmark runs settle it once.
template <int D>
DemSystem<D> settled_bed(std::size_t n, ListMode list, int threads) {
  auto sys = bench::bed<D>(n, list, threads);
  const std::string dir = "/tmp/granflow_dem_bench_cache";
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/bed_" + std::to_string(D) + "d_" + std::to_string(n) + ".bin";
  {
    std::ifstream in(file, std::ios::binary);
    if (in) {
      BinaryReader r(in);
      auto ok = bench::bed<D>(n, list, threads);
      ok.load_state(r);
      ok.settings() = sys.settings();
      ok.force_rebuild(true);  // the list layout (half/full) of this run
      return ok;
    }
  }
  SettleSettings st;
  st.damping = 30.0;  // preparation only: rows fall ≤ 1.5 mm into contact, then rest
  st.max_time = 0.06;
  st.rest_speed = 0.05;
  const auto t0 = std::chrono::steady_clock::now();
  const double t = settle(sys, st);
  std::fprintf(stderr, "  (settled %zu particles in %.3f s simulated, %.1f s wall; cached in %s)\n",
               n, t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
               file.c_str());
  std::ostringstream buf;
  BinaryWriter w(buf);
  sys.save_state(w);
  std::ofstream(file, std::ios::binary) << buf.str();
  return sys;
}

template <int D>
void run_bed(std::size_t n, int threads, ListMode list, int steps) {
  auto sys = settled_bed<D>(n, list, threads);
  const auto builds0 = sys.list_builds();
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_seconds();
  for (int k = 0; k < steps; ++k) sys.step();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = cpu_seconds() - c0;
  const auto stats = sys.contact_stats();
  std::printf(
      "%dD  %7zu  %7d  %-4s  %6d  %9.3f  %10.3e  %8.3f  %10.3e  %8lld  %8.2f  %8.0f  %8.0f\n", D, n,
      threads, list == ListMode::Half ? "half" : "full", steps, secs,
      static_cast<double>(n) * steps / secs, cpu, static_cast<double>(n) * steps / cpu,
      static_cast<long long>(sys.list_builds() - builds0),
      2.0 * stats.contacts / static_cast<double>(n), static_cast<double>(sys.memory_bytes()) / n,
      peak_rss_mb() * 1048576.0 / n);
  std::fflush(stdout);
}

void beds(bool quick) {
  std::printf("settled bed of the bidisperse mixture (contacts/p = mean coordination)\n");
  std::printf(
      "dim N        threads  list  steps   wall_s     p-steps/s   rebuilds  "
      "contacts/p  B/p(arrays)  B/p(peak RSS, cumulative)\n");
  for (std::size_t n : {std::size_t{10000}, std::size_t{100000}}) {
    if (quick && n > 10000) break;
    const int steps = n > 10000 ? 200 : 1000;
    for (int threads : {1, 2}) {
      run_bed<2>(n, threads, ListMode::Half, steps);
      if (threads == 2) run_bed<2>(n, threads, ListMode::Full, steps);
    }
    for (int threads : {1, 2}) {
      run_bed<3>(n, threads, ListMode::Half, steps);
      if (threads == 2) run_bed<3>(n, threads, ListMode::Full, steps);
    }
  }
}

void collapse(const std::string& list, int threads, std::int64_t max_steps) {
  omp_set_num_threads(threads);
  const std::string text =
      "[case]\ntype = \"column_collapse\"\ndimension = 2\nend_time = 1.0\n"
      "[dem]\nneighbor_list = \"" +
      list + "\"\n";
  const Config cfg = Config::load_string(text, "bench", all_parameters());
  const auto t_pack = std::chrono::steady_clock::now();
  auto sim = make_dem_simulation(cfg, "/tmp/granflow_dem_bench_cache");
  const double pack_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_pack).count();
  auto steps = static_cast<std::int64_t>(std::llround(1.0 / sim->time_step()));
  if (max_steps > 0) steps = std::min(steps, max_steps);
  double builds0 = 0;
  for (const auto& q : sim->diagnostics())
    if (q.name == "list_builds") builds0 = q.value;  // those of the packing
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_seconds();
  for (std::int64_t k = 0; k < steps; ++k) sim->step();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = cpu_seconds() - c0;
  double builds = 0, overlap = 0;
  for (const auto& q : sim->diagnostics()) {
    if (q.name == "list_builds") builds = q.value;
    if (q.name == "max_overlap_ratio") overlap = q.value;
  }
  const auto health = sim->health_problem();
  std::printf(
      "2D collapse: N = %zu, list %s, %d threads, %lld steps of %.3g s: %.2f s wall "
      "(%.3e particle-steps/s), %.2f CPU s (%.3e per CPU s), %g list builds, max overlap/d "
      "%.3f, setup (pack or cache) %.1f s%s\n",
      sim->particle_count(), list.c_str(), threads, static_cast<long long>(steps), sim->time_step(),
      secs, sim->particle_count() * static_cast<double>(steps) / secs, cpu,
      sim->particle_count() * static_cast<double>(steps) / cpu, builds - builds0, overlap, pack_s,
      health ? (", HEALTH: " + *health).c_str() : "");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  std::printf("OpenMP max threads %d; the machine may be shared with other builds\n",
              omp_get_max_threads());
  if (what == "all" || what == "bed" || what == "quick") beds(what == "quick");
  if (what == "all" || what == "collapse") {
    const std::int64_t max_steps = argc > 2 ? std::atoll(argv[2]) : 0;
    const int only = argc > 3 ? std::atoi(argv[3]) : 0;  // 0: 1 and 2 threads
    if (only != 2) collapse("half", 1, max_steps);
    if (only == 1) return 0;
    collapse("half", 2, max_steps);
    collapse("full", 2, max_steps);
  }
  return 0;
}

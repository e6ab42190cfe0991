#include "granflow/parallel/mpi_session.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <iostream>
#include <streambuf>
#include <thread>

#include "granflow/io/atomic_file.hpp"

#if GRANFLOW_HAS_MPI
#include <mpi.h>

#include "granflow/parallel/lockstep_file.hpp"
#endif

namespace granflow::parallel {

namespace {
bool g_active = false;
int g_rank = 0, g_size = 1;

// Swallows what the ranks other than 0 would print to std::cerr (progress, "done" lines): rank
// 0 speaks for the run. A rank's own failure goes to the C stream stderr, which stays open.
class NullBuffer : public std::streambuf {
 protected:
  int overflow(int c) override { return c == EOF ? 0 : c; }
};
NullBuffer g_null;

[[maybe_unused]] bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

/// The launcher's value of the first of `names` that is set, or `otherwise`.
[[maybe_unused]] int launcher_number(std::initializer_list<const char*> names, int otherwise) {
  for (const char* v : names)
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return otherwise;
}
}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
#if GRANFLOW_HAS_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_active = true;
  if (g_rank != 0) {
    set_file_writes(false);
    if (std::freopen("/dev/null", "w", stdout) == nullptr) std::fclose(stdout);
    std::cerr.rdbuf(&g_null);
  }
#else
  (void)argc;
  (void)argv;
  // Without MPI every process of `mpirun -np N` would run the whole case into the same folder.
  const int size = launcher_number({"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}, 1);
  if (size > 1) {
    if (launcher_number({"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}, 0) == 0)
      std::fprintf(stderr,
                   "granflow: error: started on %d MPI processes, but this granflow is built "
                   "without MPI (GRANFLOW_MPI=OFF, or libopenmpi-dev missing when it was "
                   "configured): run it without mpirun, or rebuild with MPI (scripts/deps "
                   "installs libopenmpi-dev)\n",
                   size);
    std::exit(2);
  }
#endif
}

MpiSession::~MpiSession() {
#if GRANFLOW_HAS_MPI
  if (g_active) MPI_Finalize();
#endif
}

bool mpi_active() {
  return g_active;
}
int mpi_rank() {
  return g_rank;
}
int mpi_size() {
  return g_size;
}
const SharedFileReading* shared_file_reading() {
#if GRANFLOW_HAS_MPI
  if (g_size > 1) {
    static const LockstepReading world(MPI_COMM_WORLD);
    return &world;
  }
#endif
  return nullptr;
}

bool built_with_mpi() {
  return GRANFLOW_HAS_MPI != 0;
}

bool any_rank(bool here) {
#if GRANFLOW_HAS_MPI
  if (g_active && g_size > 1) {
    int v = here ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return v != 0;
  }
#endif
  return here;
}

void wait_for_all_ranks() {
#if GRANFLOW_HAS_MPI
  if (!g_active || g_size <= 1) return;
  // Polled with pauses, not MPI_Barrier: its busy wait would take a core from the rank that
  // works meanwhile (rank 0 packing a bed) when the ranks share a machine's cores.
  MPI_Request request;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
#endif
}

void mpi_abort(int code) {
  std::fflush(stderr);
#if GRANFLOW_HAS_MPI
  if (g_active) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace granflow::parallel

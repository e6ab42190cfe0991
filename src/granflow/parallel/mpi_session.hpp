#pragma once
// MPI for the whole process (docs/parallel.md): initialised only when the process was started
// by an MPI launcher (mpirun sets OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_SIZE), so a plain
// `granflow` never touches MPI. On ranks other than 0, files are not written (rank 0 writes the
// one run folder) and standard output is discarded.
#include "granflow/core/shared_file_reading.hpp"

namespace granflow::parallel {

class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

/// Whether MPI is running (an MpiSession under a launcher, built with MPI).
bool mpi_active();
/// This process's rank and the number of ranks (0 and 1 without MPI).
int mpi_rank();
int mpi_size();
/// Whether `here` holds on any rank (every rank calls it at the same point; `here` alone
/// without MPI).
bool any_rank(bool here);
/// Returns once every rank has called it, each waiting without taking its core (a no-op
/// without MPI).
void wait_for_all_ranks();
/// Stops every rank with `code` (after this rank's message is out): a failure on one rank
/// that the others, waiting in a collective, would never see.
[[noreturn]] void mpi_abort(int code);
/// How every rank reads a file that each parses whole in lockstep (rank 0 reads the disk,
/// lockstep_file.hpp): over all ranks on several, null on one rank or without MPI.
const SharedFileReading* shared_file_reading();
/// Whether this build has MPI.
bool built_with_mpi();

}  // namespace granflow::parallel

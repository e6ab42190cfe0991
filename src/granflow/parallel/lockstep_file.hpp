#pragma once
// A file that every rank of a communicator parses whole, in lockstep, while rank 0 alone reads
// it from disk (docs/parallel.md Output): each block rank 0 reads (64 KiB, or a longer read
// whole) is broadcast, so the
// ranks of a restart read the checkpoint once between them instead of once each, and only rank
// 0 takes its checksum. The ranks must make the same reads and seeks in the same order (their
// parse may keep different parts of what they read); every block's place travels with it, and
// a rank that asks for another place stops the run (a programming error, not bad input).
// Compiled with MPI only (GRANFLOW_HAS_MPI).
#if GRANFLOW_HAS_MPI
#include <mpi.h>

#include <cstdint>
#include <fstream>
#include <memory>
#include <streambuf>
#include <vector>

#include "granflow/core/shared_file_reading.hpp"

namespace granflow::parallel {

class LockstepFileBuf : public std::streambuf {
 public:
  /// The file `path` on rank 0 (opened there; `path` is not touched elsewhere), read from `at`.
  LockstepFileBuf(MPI_Comm comm, const std::filesystem::path& path, std::streamoff at);

 protected:
  int_type underflow() override;
  /// A read longer than a block goes from rank 0's file straight into `to` on every rank (one
  /// broadcast for a chunk of an array, not one per block).
  std::streamsize xsgetn(char* to, std::streamsize n) override;
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override;
  pos_type seekpos(pos_type pos, std::ios_base::openmode) override;

 private:
  /// Where the next byte comes from: in the block, or next_ where there is none.
  std::int64_t here() const;
  /// Bytes [at, at + n) of the file into `to` on every rank, as many as there are (−1: rank 0
  /// could not read them).
  std::int64_t fetch(std::int64_t at, char* to, std::int64_t n);
  MPI_Comm comm_;
  int rank_ = 0;
  std::ifstream file_;  // rank 0 only
  std::int64_t size_ = 0;
  std::vector<char> block_;
  std::int64_t block_at_ = 0;  // the file offset of block_[0]
  std::int64_t next_ = 0;      // where the next block starts (no block held)
};

/// SharedFileReading over MPI ranks: check_once on rank 0 with its verdict broadcast, open as
/// a LockstepFileBuf.
class LockstepReading : public SharedFileReading {
 public:
  explicit LockstepReading(MPI_Comm comm) : comm_(comm) {}
  void check_once(const std::function<void()>& check) const override;
  std::unique_ptr<std::istream> open(const std::filesystem::path& path,
                                     std::streamoff at) const override;

 private:
  MPI_Comm comm_;
};

}  // namespace granflow::parallel
#endif  // GRANFLOW_HAS_MPI

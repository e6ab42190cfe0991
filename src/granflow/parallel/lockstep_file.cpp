// Compiled with MPI only (GRANFLOW_HAS_MPI).
#if GRANFLOW_HAS_MPI
#include "granflow/parallel/lockstep_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "granflow/core/error.hpp"

namespace granflow::parallel {

namespace {
constexpr std::int64_t kBlock = std::int64_t{1} << 16;

/// A stream that owns its LockstepFileBuf.
class LockstepStream : public std::istream {
 public:
  LockstepStream(MPI_Comm comm, const std::filesystem::path& path, std::streamoff at)
      : std::istream(nullptr), buf_(comm, path, at) {
    rdbuf(&buf_);
  }

 private:
  LockstepFileBuf buf_;
};
}  // namespace

LockstepFileBuf::LockstepFileBuf(MPI_Comm comm, const std::filesystem::path& path,
                                 std::streamoff at)
    : comm_(comm), next_(at) {
  MPI_Comm_rank(comm_, &rank_);
  std::int64_t head[2] = {0, 0};  // opened, size
  if (rank_ == 0) {
    file_.open(path, std::ios::binary | std::ios::ate);
    if (file_) head[0] = 1, head[1] = static_cast<std::int64_t>(file_.tellg());
  }
  MPI_Bcast(head, 2, MPI_INT64_T, 0, comm_);
  if (head[0] == 0) throw CollectiveRunError("cannot open " + path.string() + " on rank 0");
  size_ = head[1];
}

std::int64_t LockstepFileBuf::here() const {
  return eback() != nullptr ? block_at_ + (gptr() - eback()) : next_;
}

std::int64_t LockstepFileBuf::fetch(std::int64_t at, char* to, std::int64_t n) {
  std::int64_t head[2] = {at, 0};  // the bytes' place and count (−1: rank 0 could not read)
  if (rank_ == 0 && at < size_) {
    const std::int64_t m = std::min(n, size_ - at);
    file_.clear();
    file_.seekg(at);
    file_.read(to, static_cast<std::streamsize>(m));
    head[1] = file_ ? m : -1;
  }
  MPI_Bcast(head, 2, MPI_INT64_T, 0, comm_);
  if (head[0] != at) {
    std::fprintf(stderr,
                 "granflow: rank %d reads byte %lld of a shared file where rank 0 reads byte "
                 "%lld: the ranks' reads are not in lockstep (a bug)\n",
                 rank_, static_cast<long long>(at), static_cast<long long>(head[0]));
    MPI_Abort(comm_, 70);
  }
  constexpr std::int64_t kMostPerBroadcast = std::int64_t{1} << 30;  // MPI counts are int
  for (std::int64_t done = 0; done < head[1]; done += kMostPerBroadcast)
    MPI_Bcast(to + done, static_cast<int>(std::min(kMostPerBroadcast, head[1] - done)), MPI_CHAR, 0,
              comm_);
  return head[1];
}

LockstepFileBuf::int_type LockstepFileBuf::underflow() {
  if (gptr() != nullptr && gptr() < egptr()) return traits_type::to_int_type(*gptr());
  const std::int64_t at = here();
  setg(nullptr, nullptr, nullptr);
  next_ = at;
  block_.resize(static_cast<std::size_t>(kBlock));
  const std::int64_t got = fetch(at, block_.data(), kBlock);
  if (got <= 0) return traits_type::eof();  // the end, or a failed read: as a file's
  block_at_ = at;
  setg(block_.data(), block_.data(), block_.data() + got);
  return traits_type::to_int_type(*gptr());
}

std::streamsize LockstepFileBuf::xsgetn(char* to, std::streamsize n) {
  std::streamsize done = 0;
  if (gptr() != nullptr) {
    done = std::min<std::streamsize>(n, egptr() - gptr());
    std::copy(gptr(), gptr() + done, to);
    gbump(static_cast<int>(done));
  }
  while (done < n) {
    if (n - done >= kBlock) {
      const std::int64_t at = here();
      setg(nullptr, nullptr, nullptr);
      const std::int64_t got = fetch(at, to + done, n - done);
      next_ = at + std::max<std::int64_t>(got, 0);
      if (got <= 0) break;
      done += got;
      continue;
    }
    if (traits_type::eq_int_type(underflow(), traits_type::eof())) break;
    const std::streamsize take = std::min<std::streamsize>(n - done, egptr() - gptr());
    std::copy(gptr(), gptr() + take, to + done);
    gbump(static_cast<int>(take));
    done += take;
  }
  return done;
}

LockstepFileBuf::pos_type LockstepFileBuf::seekoff(off_type off, std::ios_base::seekdir dir,
                                                   std::ios_base::openmode) {
  const std::int64_t base = dir == std::ios_base::beg   ? 0
                            : dir == std::ios_base::cur ? here()
                                                        : size_;
  const std::int64_t target = base + off;
  if (target < 0 || target > size_) return pos_type(off_type(-1));
  if (eback() != nullptr && target >= block_at_ && target <= block_at_ + (egptr() - eback())) {
    setg(eback(), eback() + (target - block_at_), egptr());
  } else {
    setg(nullptr, nullptr, nullptr);
    next_ = target;
  }
  return pos_type(off_type(target));
}

LockstepFileBuf::pos_type LockstepFileBuf::seekpos(pos_type pos, std::ios_base::openmode which) {
  return seekoff(off_type(pos), std::ios_base::beg, which);
}

void LockstepReading::check_once(const std::function<void()>& check) const {
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  std::string message;
  if (rank == 0) {
    try {
      check();
    } catch (const std::exception& e) {
      message = e.what();
      if (message.empty()) message = "the check failed";
    }
  }
  std::int64_t length = static_cast<std::int64_t>(message.size());
  MPI_Bcast(&length, 1, MPI_INT64_T, 0, comm_);
  if (length == 0) return;
  message.resize(static_cast<std::size_t>(length));
  MPI_Bcast(message.data(), static_cast<int>(length), MPI_CHAR, 0, comm_);
  throw CollectiveRunError(message);
}

std::unique_ptr<std::istream> LockstepReading::open(const std::filesystem::path& path,
                                                    std::streamoff at) const {
  return std::make_unique<LockstepStream>(comm_, path, at);
}

}  // namespace granflow::parallel
#endif  // GRANFLOW_HAS_MPI

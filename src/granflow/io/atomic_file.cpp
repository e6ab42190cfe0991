#include "granflow/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <ostream>
#include <streambuf>
#include <string>

#include "granflow/core/error.hpp"

namespace granflow {
namespace {

std::string errno_text(int err) {
  return std::strerror(err);
}

// Unique within the process (counter) and across processes (pid): two writers of the same file
// never share a temporary.
std::filesystem::path temporary_beside(const std::filesystem::path& path) {
  static std::atomic<unsigned long> counter{0};
  const auto n = counter.fetch_add(1);
  std::string name(".");
  name += path.filename().string();
  name += ".tmp-";
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(n);
  return path.parent_path() / name;
}

// Removes the temporary unless released: no partial file survives a failure.
class TemporaryFile {
 public:
  explicit TemporaryFile(std::filesystem::path p) : path_(std::move(p)) {}
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!released_) ::unlink(path_.c_str());
  }
  int& fd() { return fd_; }
  const std::filesystem::path& path() const { return path_; }
  void release() { released_ = true; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  bool released_ = false;
};

}  // namespace

void write_all(int fd, std::string_view bytes, const std::filesystem::path& path) {
  const char* data = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw RunError("cannot write " + path.string() + ": write failed: " + errno_text(errno));
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

namespace {
std::atomic<bool> g_file_writes{true};
}  // namespace

void set_file_writes(bool on) {
  g_file_writes = on;
}
bool file_writes_enabled() {
  return g_file_writes;
}

void write_file_atomic(const std::filesystem::path& path, std::string_view contents) {
  if (file_writes_enabled()) write_own_file_atomic(path, contents);
}

namespace {

[[noreturn]] void fail_writing(const std::filesystem::path& path, const std::string& what,
                               int err) {
  throw RunError("cannot write " + path.string() + ": " + what + ": " + errno_text(err));
}

// Flushes the written temporary (open as tmp.fd()) to disk and renames it to `path`.
void commit(TemporaryFile& tmp, const std::filesystem::path& path) {
  const std::filesystem::path& tmp_path = tmp.path();
  const auto fail = [&](const std::string& what, int err) { fail_writing(path, what, err); };
  const int fd = tmp.fd();
  // The data must be on disk before the rename makes it visible under the final name.
  if (::fsync(fd) != 0) fail("fsync failed", errno);
  tmp.fd() = -1;
  if (::close(fd) != 0) fail("close failed", errno);
  if (::rename(tmp_path.c_str(), path.c_str()) != 0) fail("rename failed", errno);
  tmp.release();

  // Make the rename itself durable; failure here is not an error of the contents.
  const auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

// A created, empty temporary beside `path`, open with `flags`, removed again unless committed.
std::unique_ptr<TemporaryFile> create_temporary(const std::filesystem::path& path, int flags) {
  if (path.filename().empty()) throw RunError("cannot write '" + path.string() + "': no file name");
  const auto tmp_path = temporary_beside(path);
  const int fd = ::open(tmp_path.c_str(), flags | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail_writing(path, "cannot create temporary " + tmp_path.string(), errno);
  auto tmp = std::make_unique<TemporaryFile>(tmp_path);
  tmp->fd() = fd;
  return tmp;
}

// Accepts and drops every byte (the ranks that write no files).
class DiscardBuffer : public std::streambuf {
 protected:
  int_type overflow(int_type c) override { return traits_type::not_eof(c); }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

}  // namespace

void write_own_file_atomic(const std::filesystem::path& path, std::string_view contents) {
  const auto tmp = create_temporary(path, O_WRONLY);
  write_all(tmp->fd(), contents, path);
  commit(*tmp, path);
}

void write_file_atomic_streamed(const std::filesystem::path& path,
                                const std::function<void(std::ostream&)>& fill,
                                const std::function<void(int fd)>& seal) {
  if (!file_writes_enabled()) {
    DiscardBuffer discard;
    std::ostream out(&discard);
    fill(out);
    return;
  }
  write_own_file_atomic_streamed(path, fill, seal);
}

void write_own_file_atomic_streamed(const std::filesystem::path& path,
                                    const std::function<void(std::ostream&)>& fill,
                                    const std::function<void(int fd)>& seal) {
  const auto tmp = create_temporary(path, O_RDWR);
  {
    // A second, buffered handle on the same file for the stream; the descriptor is `seal`'s.
    std::ofstream out(tmp->path(), std::ios::binary | std::ios::in | std::ios::out);
    if (!out) fail_writing(path, "cannot open temporary " + tmp->path().string(), errno);
    fill(out);
    out.close();
    if (!out) fail_writing(path, "write failed", errno);
  }
  if (seal) seal(tmp->fd());
  commit(*tmp, path);
}

std::size_t remove_stale_temporaries(const std::filesystem::path& dir) {
  if (!file_writes_enabled()) return 0;  // the writing rank's to clean
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto mark = name.rfind(".tmp-");
    if (name.empty() || name[0] != '.' || mark == std::string::npos) continue;
    // ".NAME.tmp-PID-N": the writer's process id sits between the mark and the last dash.
    const auto dash = name.find('-', mark + 5);
    if (dash == std::string::npos) continue;
    const std::string pid_text = name.substr(mark + 5, dash - mark - 5);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos ||
        pid_text.size() > 9)
      continue;
    const auto pid = static_cast<pid_t>(std::stol(pid_text));
    const bool alive = ::kill(pid, 0) == 0 || errno == EPERM;
    if (alive) continue;
    if (std::filesystem::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

}  // namespace granflow

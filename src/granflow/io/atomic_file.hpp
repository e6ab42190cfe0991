#pragma once
// Writes a file so that a crash never leaves it half-written: temporary file + rename.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string_view>

namespace granflow {

/// Writes all of `bytes` to the open file `fd` (retrying short and interrupted writes). Throws
/// RunError naming `path` on failure.
void write_all(int fd, std::string_view bytes, const std::filesystem::path& path);

/// Writes `contents` to `path` atomically (same-directory temporary, flush, rename).
/// Throws RunError naming the path on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

/// Writes `path` atomically from a stream, for a file too large to hold in memory beside what
/// it is made of: `fill` writes the contents into a temporary file beside `path` (it may seek
/// back within what it wrote), then `seal` gets the temporary's descriptor, to read it back and
/// append (a checksum), before the flush and rename of write_file_atomic. Where file writes are
/// off, `fill` still runs (it may take part in collective operations) into a stream that
/// discards, and `seal` does not.
void write_file_atomic_streamed(const std::filesystem::path& path,
                                const std::function<void(std::ostream&)>& fill,
                                const std::function<void(int fd)>& seal = {});

/// write_file_atomic even where file writes are off: a rank's own file (its piece of a frame).
void write_own_file_atomic(const std::filesystem::path& path, std::string_view contents);
/// write_file_atomic_streamed even where file writes are off (a rank's piece of a frame).
void write_own_file_atomic_streamed(const std::filesystem::path& path,
                                    const std::function<void(std::ostream&)>& fill,
                                    const std::function<void(int fd)>& seal = {});
/// Whether this process writes files (write_file_atomic, GrowingTextFile, the run log): off on
/// the ranks of an MPI run other than 0, whose one run folder rank 0 writes.
void set_file_writes(bool on);
bool file_writes_enabled();

/// Removes the temporaries that a killed writer left in `dir` (".NAME.tmp-PID-N" whose process
/// no longer exists); a restart calls it on the run folder. Returns how many were removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace granflow

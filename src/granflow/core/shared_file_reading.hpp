#pragma once
// How the processes of a distributed run read one file that each of them parses whole and in
// lockstep, making the same reads and seeks in the same order (a checkpoint at a restart): the
// first process alone reads it from disk and passes each block on to the others
// (parallel/lockstep_file.hpp; docs/parallel.md Output). A plain run reads its files itself.
#include <filesystem>
#include <functional>
#include <ios>
#include <istream>
#include <memory>

namespace granflow {

class SharedFileReading {
 public:
  virtual ~SharedFileReading() = default;
  /// Runs `check` on the first process alone (a file's checksum); the error it throws, if any,
  /// is thrown on every process as a CollectiveRunError with the same message. Every process
  /// calls it at the same point.
  virtual void check_once(const std::function<void()>& check) const = 0;
  /// The file at `path` as a stream placed at `at`, on every process (each calls it at the same
  /// point, then reads the stream in lockstep with the others).
  virtual std::unique_ptr<std::istream> open(const std::filesystem::path& path,
                                             std::streamoff at) const = 0;
};

}  // namespace granflow

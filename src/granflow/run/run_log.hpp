#pragma once
// log.txt of a run folder: one line per event, flushed at once, so a crash keeps every line.
#include <filesystem>
#include <fstream>
#include <string>

#include "granflow/core/error.hpp"

namespace granflow {

/// Appends lines to a run's log.txt (a restart appends to the same file).
class RunLog {
 public:
  explicit RunLog(const std::filesystem::path& path) : out_(path, std::ios::app) {
    if (!out_) throw RunError("cannot write " + path.string());
  }
  void line(const std::string& s) {
    out_ << s << '\n';
    out_.flush();
  }

 private:
  std::ofstream out_;
};

}  // namespace granflow

#pragma once
// log.txt of a run folder: one line per event, flushed at once, so a crash keeps every line.
#include <filesystem>
#include <fstream>
#include <string>

#include "granflow/core/error.hpp"
#include "granflow/io/atomic_file.hpp"

namespace granflow {

/// Appends lines to a run's log.txt (a restart appends to the same file).
class RunLog {
 public:
  explicit RunLog(const std::filesystem::path& path) {
    if (!file_writes_enabled()) return;  // another rank writes the log
    out_.open(path, std::ios::app);
    if (!out_) throw RunError("cannot write " + path.string());
  }
  void line(const std::string& s) {
    if (!out_.is_open()) return;
    out_ << s << '\n';
    out_.flush();
  }

 private:
  std::ofstream out_;
};

}  // namespace granflow

#pragma once
// Runs the granflow executable from a test and captures its exit code and output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace granflow::test {

struct CommandResult {
  int code = -1;
  std::string output;  // stdout and stderr together
};

inline CommandResult run_command(const std::string& cmd) {
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// Runs granflow with a packing cache shared by all tests, so a case packs once per suite.
/// OpenMP threads wait passively unless the caller chose otherwise: tests run side by side on
/// few cores, where spinning threads make a 2-thread run many times slower (README).
inline CommandResult granflow(const std::string& args) {
  const auto cache = std::filesystem::temp_directory_path() / "granflow_tests" / ".packing-cache";
  const char* wait = std::getenv("OMP_WAIT_POLICY");
  return run_command("GRANFLOW_CACHE_DIR=" + cache.string() +
                     " OMP_WAIT_POLICY=" + std::string(wait != nullptr ? wait : "passive") + " " +
                     std::string(GRANFLOW_BINARY) + " " + args);
}

inline std::string case_file(const std::string& name) {
  return std::string(GRANFLOW_SOURCE_DIR) + "/cases/" + name;
}

/// A fresh, empty folder under the system temporary folder.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "granflow_tests" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace granflow::test

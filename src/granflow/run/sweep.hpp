#pragma once
// `granflow sweep`: one run folder per value of one or two keys, run in parallel child
// processes within a thread budget, and a table (CSV + Markdown) of the measures per value.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace granflow {

struct SweepOptions {
  std::string case_path;
  std::vector<std::string> sets;  // --set for every run
  std::vector<std::string> vary;  // "key=v1,v2,..." (one or two)
  std::filesystem::path out_dir;
  int thread_budget = 1;
  int jobs = 0;           // runs at once; 0: min(thread budget, runs)
  int ranks_per_run = 1;  // > 1: each run through `mpirun -np ranks_per_run` (docs/parallel.md)
};

/// A key and its values from "key=v1,v2,...". Throws InputError on a malformed argument.
struct VariedKey {
  std::string key;
  std::vector<std::string> values;
};
VariedKey parse_vary(const std::string& arg);

/// Returns the exit code: 0 when every run succeeded, 1 when some failed, 2 for bad input.
int run_sweep(const SweepOptions& options, std::ostream& console);

}  // namespace granflow

#include "granflow/run/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "granflow/core/error.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/run/case_loader.hpp"
#include "granflow/run/study_runs.hpp"
#include "granflow/study/sweep_table.hpp"

namespace granflow {

namespace fs = std::filesystem;

VariedKey parse_vary(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
    throw InputError(fmt::format("--vary {}: expected key=v1,v2,...", arg));
  VariedKey v{arg.substr(0, eq), {}};
  std::string rest = arg.substr(eq + 1);
  for (std::size_t start = 0;;) {
    const auto comma = rest.find(',', start);
    const std::string value = rest.substr(start, comma - start);
    char* end = nullptr;
    std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0')
      throw InputError(
          fmt::format("--vary {}: '{}' is not a number (sweeps vary numeric keys)", arg, value));
    v.values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return v;
}

int run_sweep(const SweepOptions& o, std::ostream& console) {
  if (o.vary.empty() || o.vary.size() > 2)
    throw InputError("sweep: give one or two --vary key=v1,v2,...");
  std::vector<VariedKey> keys;
  for (const auto& a : o.vary) keys.push_back(parse_vary(a));
  if (keys.size() == 2 && keys[0].key == keys[1].key)
    throw InputError("sweep: the two --vary keys are the same: " + keys[0].key);

  // The runs: the values of one key, or the grid of two.
  std::vector<StudyRun> runs;
  std::vector<std::vector<std::pair<std::string, double>>> params;
  const std::size_t n1 = keys.size() == 2 ? keys[1].values.size() : 1;
  for (const auto& v0 : keys[0].values)
    for (std::size_t j = 0; j < n1; ++j) {
      StudyRun r;
      r.sets = {keys[0].key + "=" + v0};
      r.name = r.sets[0];
      std::vector<std::pair<std::string, double>> p = {{keys[0].key, std::stod(v0)}};
      if (keys.size() == 2) {
        r.sets.push_back(keys[1].key + "=" + keys[1].values[j]);
        r.name += "," + r.sets[1];
        p.emplace_back(keys[1].key, std::stod(keys[1].values[j]));
      }
      r.dir = o.out_dir / r.name;
      runs.push_back(std::move(r));
      params.push_back(std::move(p));
    }
  const Config base = load_case(o.case_path, o.sets);
  const int budget = std::max(1, o.thread_budget);
  const int jobs = o.jobs > 0 ? o.jobs : std::min<int>(budget, static_cast<int>(runs.size()));
  const int threads = std::max(1, budget / jobs);

  fs::create_directories(o.out_dir);
  nlohmann::json j;
  j["case"] = fs::absolute(o.case_path).string();
  j["sets"] = o.sets;
  for (const auto& k : keys) j["vary"][k.key] = k.values;
  for (const auto& r : runs) j["runs"].push_back({{"name", r.name}, {"sets", r.sets}});
  j["jobs"] = jobs;
  j["threads_per_run"] = threads;
  write_file_atomic(o.out_dir / "sweep.json", j.dump(2) + "\n");
  console << fmt::format("granflow sweep: {} runs, {} at a time with {} thread(s) each, in {}\n",
                         runs.size(), jobs, threads, o.out_dir.string());

  execute_study_runs(o.case_path, o.sets, runs, jobs, threads, o.ranks_per_run);

  std::vector<SweepRow> rows;
  int failed = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    rows.push_back({runs[i].name, params[i], runs[i].measures});
    if (runs[i].exit_code != 0) {
      ++failed;
      console << fmt::format("  {}: FAILED (exit {}), see {}\n", runs[i].name, runs[i].exit_code,
                             (runs[i].dir / "console.log").string());
    } else {
      console << fmt::format("  {}: done\n", runs[i].name);
    }
  }
  // The base case's fixed parameters decide whether the paper's figures apply (Table 3 holds
  // μ_s = 0.4 and e = 0.12).
  SweepTableInfo info{base.string("case.type"), base.string("case.method"), {}};
  for (const char* k : {"dem.friction", "dem.restitution"}) {
    const bool varied =
        std::any_of(keys.begin(), keys.end(), [&](const auto& v) { return v.key == k; });
    if (!varied) info.base_parameters.emplace_back(k, base.real(k));
  }
  write_sweep_tables(o.out_dir, rows, info);
  console << fmt::format("granflow sweep: table in {}\n", (o.out_dir / "table.md").string());
  return failed == 0 ? 0 : 1;
}

}  // namespace granflow

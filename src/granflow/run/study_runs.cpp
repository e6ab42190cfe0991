#include "granflow/run/study_runs.hpp"

#include <fmt/format.h>

#include "granflow/core/error.hpp"
#include "granflow/run/case_loader.hpp"
#include "granflow/run/child_run.hpp"
#include "granflow/study/sweep_table.hpp"

namespace granflow {

namespace fs = std::filesystem;

void execute_study_runs(const std::string& case_path, const std::vector<std::string>& common_sets,
                        std::vector<StudyRun>& runs, int jobs, int threads, int ranks) {
  std::vector<ChildRun> children;
  for (const auto& r : runs) {
    std::vector<std::string> sets = common_sets;
    sets.insert(sets.end(), r.sets.begin(), r.sets.end());
    (void)load_case(case_path, sets);  // bad input stops the study before any run starts
    fs::create_directories(r.dir);
    ChildRun c;
    c.args = {"run",       fs::absolute(case_path).string(), "--out",  r.dir.string(),
              "--threads", std::to_string(threads),          "--quiet"};
    for (const auto& s : sets) {
      c.args.push_back("--set");
      c.args.push_back(s);
    }
    c.log = r.dir / "console.log";
    c.ranks = ranks;
    children.push_back(std::move(c));
  }
  run_children(children, jobs);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    runs[i].exit_code = children[i].exit_code;
    const fs::path summary = runs[i].dir / "summary.json";
    if (runs[i].exit_code == 0 && fs::exists(summary))
      runs[i].measures = read_run_summary(summary).measures;
  }
}

}  // namespace granflow

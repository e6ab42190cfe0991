#pragma once
// The table of a parameter sweep: one row per run, its parameter values and measures, with the
// paper's numbers beside where they exist (table.csv and table.md of a sweep folder).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "granflow/core/simulation.hpp"

namespace granflow {

struct SweepRow {
  std::string run;  // the run folder's name, e.g. "dem.rolling_friction=0.05"
  std::vector<std::pair<std::string, double>> parameters;  // (config key, value)
  std::vector<Quantity> measures;                          // the run's summary measures
};

struct SweepTableInfo {
  std::string case_type;  // "column_collapse" or "drum"
  std::string method;     // "dem" or "sph"
  /// The base case's other numeric parameters (e.g. dem.friction, dem.restitution), so that
  /// the paper's figures are shown only where the paper's fixed values hold. Optional.
  std::vector<std::pair<std::string, double>> base_parameters = {};
};

/// CSV: run, the parameter keys, then every measure key (first-seen order); a measure that has
/// a paper figure in some row gets a "paper_<key>" column right after it (empty where none).
/// Numbers are written with 6 significant digits; missing or NaN values are empty cells.
std::string sweep_table_csv(const std::vector<SweepRow>& rows, const SweepTableInfo& info);
/// The same table in Markdown (units in the header), followed by the sources of the paper's
/// figures and the experiment's known facts for the case.
std::string sweep_table_markdown(const std::vector<SweepRow>& rows, const SweepTableInfo& info);
/// Writes dir/table.csv and dir/table.md (atomically).
void write_sweep_tables(const std::filesystem::path& dir, const std::vector<SweepRow>& rows,
                        const SweepTableInfo& info);

/// What a run folder's summary.json holds that a table needs.
struct RunSummary {
  std::string method, case_type;
  std::vector<Quantity> measures;
};
/// Reads summary.json: "method", "case", and "measures" as {key: number} or
/// {key: {"value": number, "unit": ...}} (null → NaN; strings, the labels, are skipped).
/// Throws InputError naming the file.
RunSummary read_run_summary(const std::filesystem::path& summary_json);

}  // namespace granflow

#pragma once
// One run of a case as an object that can be stepped in pieces: set-up (or restart from a
// checkpoint), advancing with the outputs at their times, and the end (last output, checkpoint,
// summary.json). `run_case` drives it to the end time; the Python module drives it in chunks
// with callbacks between them. The outputs depend on the simulated time only, so a run stepped
// in pieces writes the same files, bit for bit, as one stepped to the end at once.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "granflow/analysis/measures.hpp"
#include "granflow/config/config.hpp"
#include "granflow/core/progress.hpp"
#include "granflow/core/simulation.hpp"
#include "granflow/run/run_driver.hpp"
#include "granflow/run/run_log.hpp"
#include "granflow/run/run_outputs.hpp"

namespace granflow {

class RunSession {
 public:
  /// Creates the run folder, writes case.toml (a new run), builds the simulation and its
  /// measures, and resumes from out_dir/checkpoint.bin when options.restart. Writes the first
  /// output of a new run.
  RunSession(const Config& cfg, const RunOptions& options, std::ostream& console);
  ~RunSession();
  RunSession(const RunSession&) = delete;
  RunSession& operator=(const RunSession&) = delete;

  /// Steps until the time reaches `until` (to within half a step) or `max_steps` steps were
  /// made, with outputs at their times and a health check every few steps (RunError on a
  /// blow-up). `stop_requested` is asked before each step; when it answers true, the session
  /// writes a checkpoint and returns Interrupted.
  RunStatus advance(double until, std::int64_t max_steps,
                    const std::function<bool()>& stop_requested);

  /// Ends the progress line (CLI runs).
  void finish_progress();

  /// The end of the run: an output at the present time unless one was just made, a
  /// checkpoint, the measures' files and summary.json. Returns the summary's text.
  std::string finish();

  /// The run's measures over the outputs made so far, as summary.json's "measures" (JSON text).
  std::string measures_json() const;

  Simulation& simulation() { return *sim_; }
  const Simulation& simulation() const { return *sim_; }
  RunOutputs& outputs() { return *outputs_; }
  const Config& config() const { return cfg_; }
  const std::filesystem::path& out_dir() const { return options_.out_dir; }
  double end_time() const { return cfg_.real("case.end_time"); }
  bool finished() const { return finished_; }

 private:
  Config cfg_;
  RunOptions options_;
  std::ostream& console_;
  int threads_ = 0;
  RunLog log_;
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<CaseMeasures> measures_;
  std::unique_ptr<RunOutputs> outputs_;
  std::unique_ptr<ProgressReporter> progress_;
  double setup_seconds_ = 0.0;
  std::int64_t first_step_ = 0;  // the step this session started from (a restart's checkpoint)
  double time_step_ = 0.0;       // Δt when the session started: the end and output tests use it
  double wall_seconds_ = 0.0;    // time spent stepping, summed over the calls to advance
  bool finished_ = false;

  nlohmann::json measures() const;
};

}  // namespace granflow

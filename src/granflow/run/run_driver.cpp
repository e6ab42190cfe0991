#include "granflow/run/run_driver.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "granflow/cases/case_factory.hpp"
#include "granflow/core/interrupt.hpp"
#include "granflow/core/progress.hpp"
#include "granflow/core/version.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/io/digest.hpp"
#include "granflow/run/run_log.hpp"
#include "granflow/run/run_outputs.hpp"

namespace granflow {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

nlohmann::json quantities_json(const std::vector<Quantity>& qs) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& q : qs)
    j[q.name] = std::isfinite(q.value) ? nlohmann::json(q.value) : nlohmann::json(nullptr);
  return j;
}

/// The simulation and its measures, built from the case (a DEM bed is packed on first use,
/// minutes at full resolution, then read from the cache).
struct Prepared {
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<CaseMeasures> measures;
};

Prepared prepare(const Config& cfg, const RunOptions& options, std::ostream& console) {
  const fs::path cache = options.cache_dir.empty()
                             ? options.out_dir.parent_path() / ".packing-cache"
                             : options.cache_dir;
  if (options.show_progress && cfg.string("case.method") == "dem")
    console << fmt::format(
        "granflow: setting up; a new DEM packing is made once and cached in {}\n", cache.string());
  Prepared p;
  p.sim = make_simulation(cfg, cache.string(), options.show_progress ? &console : nullptr);
  p.measures = make_measures(cfg);
  return p;
}

struct LoopResult {
  RunStatus status = RunStatus::Completed;
  std::int64_t first_step = 0;  // the step the loop started from (a restart's checkpoint)
  double time_step = 0.0;       // Δt when the loop started: its end and output tests use it
  double wall_seconds = 0.0;    // the stepping loop alone
};

/// Steps to case.end_time with outputs at their times, a health check every few steps and
/// progress; stops with a checkpoint on SIGINT/SIGTERM or at options.stop_at.
LoopResult step_to_end(const Config& cfg, const RunOptions& options, Simulation& sim,
                       RunOutputs& outputs, RunLog& log, std::ostream& console) {
  const double end_time = cfg.real("case.end_time");
  install_interrupt_handlers();
  ProgressReporter progress(end_time, cfg.real("output.progress_interval"), console,
                            stderr_is_terminal());
  if (!options.restart) outputs.output();
  LoopResult r;
  r.first_step = sim.step_index();
  const auto loop_start = std::chrono::steady_clock::now();
  const double dt = sim.time_step();
  r.time_step = dt;
  constexpr int kHealthEvery = 50;
  while (sim.time() < end_time - 0.5 * dt) {
    const bool stop_requested = options.stop_at >= 0.0 && sim.time() >= options.stop_at - 0.5 * dt;
    if (interrupt_requested() || stop_requested) {
      outputs.write_checkpoint_now();
      log.line(fmt::format("{} at t={} step={}", stop_requested ? "stopped" : "interrupted",
                           sim.time(), sim.step_index()));
      console << fmt::format(
          "\ngranflow: {} at t = {:.6g} s (step {}); outputs and checkpoint are in {}.\n"
          "Resume with: granflow run --restart {}\n",
          stop_requested ? "stopped as asked (--stop-at)" : "interrupted", sim.time(),
          sim.step_index(), options.out_dir.string(), options.out_dir.string());
      r.status = RunStatus::Interrupted;
      break;
    }
    sim.step();
    if (sim.step_index() % kHealthEvery == 0) outputs.check_health();
    if (outputs.output_due(dt)) outputs.output();
    if (options.show_progress) progress.update(sim.time(), sim.step_index());
  }
  r.wall_seconds = seconds_since(loop_start);
  if (options.show_progress) progress.finish();
  return r;
}

/// summary.json: what ran, how fast, and the case's final measures.
void write_summary(const Config& cfg, const RunOptions& options, const Simulation& sim,
                   const CaseMeasures& measures, int threads, double setup_seconds,
                   const LoopResult& loop, RunLog& log) {
  const std::int64_t steps = sim.step_index() - loop.first_step;
  const double wall = loop.wall_seconds;
  nlohmann::json summary;
  summary["method"] = sim.method();
  summary["case"] = cfg.string("case.type");
  summary["dimension"] = sim.dimension();
  summary["particles"] = sim.particle_count();
  summary["steps"] = sim.step_index();
  summary["steps_this_run"] = steps;
  summary["time_step_s"] = loop.time_step;
  summary["end_time_s"] = sim.time();
  summary["setup_seconds"] = setup_seconds;
  summary["wall_seconds"] = wall;
  summary["particle_steps_per_second"] =
      wall > 0 ? static_cast<double>(steps) * static_cast<double>(sim.particle_count()) / wall
               : 0.0;
  summary["threads"] = threads;
  summary["version"] = kVersion;
  summary["git_commit"] = kGitCommit;
  summary["restarted"] = options.restart;
  summary["surface_definition"] = measures.surface_definition();
  summary["measures"] = quantities_json(measures.summary());
  for (const auto& l : measures.summary_labels()) summary["measures"][l.name] = l.text;
  summary["diagnostics"] = quantities_json(sim.diagnostics());
  // The set-up's derived quantities (time step vs its limits; a DEM bed's packing: particles,
  // height, packing fraction, contact number), and the packing's alone under "packing".
  nlohmann::json derived = nlohmann::json::array(), packing = nlohmann::json::object();
  for (const auto& q : sim.derived_quantities()) {
    const nlohmann::json v = std::isfinite(q.value) ? nlohmann::json(q.value) : nullptr;
    derived.push_back({{"name", q.name}, {"value", v}, {"unit", q.unit}, {"note", q.note}});
    if (q.name.rfind("packing_", 0) == 0) packing[q.name.substr(8)] = v;
  }
  summary["derived_quantities"] = derived;
  if (!packing.empty()) summary["packing"] = packing;
  write_file_atomic(options.out_dir / "summary.json", summary.dump(2) + "\n");
  log.line(fmt::format("done: {} steps in {:.3f} s wall ({:.4g} particle-steps/s)", steps, wall,
                       summary["particle_steps_per_second"].get<double>()));
}

}  // namespace

RunResult run_case(const Config& cfg, const RunOptions& options, std::ostream& console) {
  const fs::path dir = options.out_dir;
  fs::create_directories(dir / "frames");
  if (options.threads > 0) omp_set_num_threads(options.threads);
  const int threads = omp_get_max_threads();
  if (!options.restart) write_file_atomic(dir / "case.toml", cfg.to_toml());
  RunLog log(dir / "log.txt");
  log.line(fmt::format("granflow {} ({}) {} case={} method={} threads={}", kVersion, kGitCommit,
                       options.restart ? "restart" : "run", cfg.string("case.type"),
                       cfg.string("case.method"), threads));

  const auto setup_start = std::chrono::steady_clock::now();
  Prepared p = prepare(cfg, options, console);
  RunOutputs outputs(dir, cfg, *p.sim, *p.measures, log, digest_hex(cfg.canonical_text()));
  if (options.restart) outputs.resume(console);
  const double setup_seconds = seconds_since(setup_start);
  log.line(fmt::format("setup {:.3f} s", setup_seconds));
  if (options.show_progress && setup_seconds > 5.0)
    console << fmt::format("granflow: set up in {:.0f} s\n", setup_seconds);
  for (const auto& q : p.sim->derived_quantities())
    log.line(fmt::format("derived {} = {:.6g} {} {}", q.name, q.value, q.unit, q.note));

  const LoopResult loop = step_to_end(cfg, options, *p.sim, outputs, log, console);
  RunResult result;
  result.out_dir = dir;
  result.status = loop.status;
  result.time = p.sim->time();
  result.steps = p.sim->step_index();
  if (result.status == RunStatus::Interrupted) return result;
  outputs.finish(loop.time_step);
  write_summary(cfg, options, *p.sim, *p.measures, threads, setup_seconds, loop, log);
  return result;
}

}  // namespace granflow

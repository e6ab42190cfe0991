#include "granflow/run/run_driver.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "granflow/cases/case_factory.hpp"
#include "granflow/core/interrupt.hpp"
#include "granflow/core/progress.hpp"
#include "granflow/core/version.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/io/checkpoint.hpp"
#include "granflow/io/digest.hpp"
#include "granflow/io/frame_writer.hpp"
#include "granflow/io/growing_text_file.hpp"

namespace granflow {

namespace fs = std::filesystem;

namespace {

/// Appends lines to log.txt, flushed at each line, and echoes selected ones to the console.
class RunLog {
 public:
  explicit RunLog(const fs::path& path) : out_(path, std::ios::app) {
    if (!out_) throw RunError("cannot write " + path.string());
  }
  void line(const std::string& s) {
    out_ << s << '\n';
    out_.flush();
  }

 private:
  std::ofstream out_;
};

std::string quantities_line(const std::vector<Quantity>& qs) {
  std::string s;
  for (const auto& q : qs)
    s += fmt::format(" {}={:.6g}{}", q.name, q.value,
                     q.unit.empty() || q.unit == "-" ? "" : " " + q.unit);
  return s;
}

nlohmann::json quantities_json(const std::vector<Quantity>& qs) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& q : qs)
    j[q.name] = std::isfinite(q.value) ? nlohmann::json(q.value) : nlohmann::json(nullptr);
  return j;
}

}  // namespace

RunResult run_case(const Config& cfg, const RunOptions& options, std::ostream& console) {
  const fs::path dir = options.out_dir;
  fs::create_directories(dir / "frames");
  if (options.threads > 0) omp_set_num_threads(options.threads);
  const int threads = omp_get_max_threads();

  const std::string resolved = cfg.to_toml();
  const std::string digest = digest_hex(cfg.canonical_text());
  if (!options.restart) write_file_atomic(dir / "case.toml", resolved);
  RunLog log(dir / "log.txt");
  log.line(fmt::format("granflow {} ({}) {} case={} method={} threads={}", kVersion, kGitCommit,
                       options.restart ? "restart" : "run", cfg.string("case.type"),
                       cfg.string("case.method"), threads));

  const auto setup_start = std::chrono::steady_clock::now();
  const fs::path cache =
      options.cache_dir.empty() ? dir.parent_path() / ".packing-cache" : options.cache_dir;
  // A DEM bed is packed on first use (minutes at full resolution), then read from the cache.
  if (options.show_progress && cfg.string("case.method") == "dem")
    console << fmt::format(
        "granflow: setting up; a new DEM packing is made once and cached in {}\n", cache.string());
  std::unique_ptr<Simulation> sim = make_simulation(cfg, cache.string());
  std::unique_ptr<CaseMeasures> measures = make_measures(cfg);
  const fs::path checkpoint = dir / "checkpoint.bin";
  const CheckpointInfo expected{sim->method(), digest, 0.0, 0};

  const double end_time = cfg.real("case.end_time");
  const double interval = cfg.real("output.interval");
  const double ckpt_interval = cfg.real("output.checkpoint_interval");
  const bool frames = cfg.boolean("output.frames");
  std::int64_t frame_index = 0;  // next output index: output k is at time k * interval

  FrameWriter frame_writer(dir);
  GrowingTextFile measures_csv(dir / "measures.csv"), surface_csv(dir / "surface.csv");
  if (options.restart) {
    const CheckpointInfo info = read_checkpoint(
        checkpoint, *sim, expected, [&](BinaryReader& in) { measures->load_state(in); });
    measures_csv.load_up_to(info.time);
    surface_csv.load_up_to(info.time);
    frame_index = measures_csv.rows();  // one row per output already made
    remove_stale_temporaries(dir);
    remove_stale_temporaries(dir / "frames");
    frame_writer = FrameWriter::resume(dir, info.time);
    // The measures' accumulated state (drum time averages, the column's first frame) came
    // with the checkpoint: the summary is the same as a straight run's.
    log.line(fmt::format("restarted from {} at t={} s step={}", checkpoint.string(), info.time,
                         info.step));
    console << fmt::format("granflow: restarting {} at t = {:.6g} s (step {})\n", dir.string(),
                           info.time, info.step);
  }
  const double setup_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup_start).count();
  log.line(fmt::format("setup {:.3f} s", setup_seconds));
  if (options.show_progress && setup_seconds > 5.0)
    console << fmt::format("granflow: set up in {:.0f} s\n", setup_seconds);

  for (const auto& q : sim->derived_quantities())
    log.line(fmt::format("derived {} = {:.6g} {} {}", q.name, q.value, q.unit, q.note));

  double last_checkpoint_time = sim->time();
  auto write_checkpoint_now = [&] {
    write_checkpoint(checkpoint, *sim,
                     CheckpointInfo{sim->method(), digest, sim->time(), sim->step_index()},
                     [&](BinaryWriter& out) { measures->save_state(out); });
    last_checkpoint_time = sim->time();
  };
  auto check_health = [&] {
    if (auto problem = sim->health_problem())
      throw RunError(
          fmt::format("the run blew up at step {} (t = {:.6g} s): {}. The last good frame "
                      "and checkpoint are in {}",
                      sim->step_index(), sim->time(), *problem, dir.string()));
  };
  auto output = [&] {
    ParticleFrame frame = sim->particles();
    frame.time = sim->time();
    check_health();
    FrameMeasures m = measures->at_frame(frame);
    if (measures_csv.empty()) {
      std::string header = "time";
      for (const auto& q : m.values) header += "," + q.name;
      measures_csv.append(header + "\n");
      surface_csv.append("time,x,y\n");
    }
    std::string row = fmt::format("{:.9g}", sim->time());
    for (const auto& q : m.values) row += fmt::format(",{:.9g}", q.value);
    measures_csv.append(row + "\n");
    std::string surf;
    for (std::size_t i = 0; i < m.surface.x.size(); ++i)
      surf += fmt::format("{:.9g},{:.9g},{:.9g}\n", sim->time(), m.surface.x[i], m.surface.y[i]);
    surface_csv.append(surf);
    if (frames) frame_writer.write(frame, sim->walls());
    measures_csv.flush();
    surface_csv.flush();
    log.line(fmt::format("t={:.6g} step={}{}{}", sim->time(), sim->step_index(),
                         quantities_line(sim->diagnostics()), quantities_line(m.values)));
    ++frame_index;
    if (ckpt_interval <= 0.0 || sim->time() - last_checkpoint_time >= ckpt_interval - 1e-12)
      write_checkpoint_now();
  };

  install_interrupt_handlers();
  ProgressReporter progress(end_time, cfg.real("output.progress_interval"), console,
                            stderr_is_terminal());
  if (!options.restart) output();
  const std::int64_t first_step = sim->step_index();
  const auto loop_start = std::chrono::steady_clock::now();
  RunResult result;
  result.out_dir = dir;
  const double dt = sim->time_step();
  constexpr int kHealthEvery = 50;
  while (sim->time() < end_time - 0.5 * dt) {
    const bool stop_requested = options.stop_at >= 0.0 && sim->time() >= options.stop_at - 0.5 * dt;
    if (interrupt_requested() || stop_requested) {
      write_checkpoint_now();
      log.line(fmt::format("{} at t={} step={}", stop_requested ? "stopped" : "interrupted",
                           sim->time(), sim->step_index()));
      console << fmt::format(
          "\ngranflow: {} at t = {:.6g} s (step {}); outputs and checkpoint are in {}.\n"
          "Resume with: granflow run --restart {}\n",
          stop_requested ? "stopped as asked (--stop-at)" : "interrupted", sim->time(),
          sim->step_index(), dir.string(), dir.string());
      result.status = RunStatus::Interrupted;
      break;
    }
    sim->step();
    if (sim->step_index() % kHealthEvery == 0) check_health();
    if (sim->time() >= frame_index * interval - 0.5 * dt) output();
    if (options.show_progress) progress.update(sim->time(), sim->step_index());
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  if (options.show_progress) progress.finish();
  result.time = sim->time();
  result.steps = sim->step_index();
  if (result.status == RunStatus::Interrupted) return result;
  if (frame_index == 0 || std::abs((frame_index - 1) * interval - sim->time()) > 0.5 * dt) output();
  write_checkpoint_now();
  for (const auto& f : measures->files()) write_file_atomic(dir / f.name, f.contents);

  const std::int64_t steps = sim->step_index() - first_step;
  nlohmann::json summary;
  summary["method"] = sim->method();
  summary["case"] = cfg.string("case.type");
  summary["dimension"] = sim->dimension();
  summary["particles"] = sim->particle_count();
  summary["steps"] = sim->step_index();
  summary["steps_this_run"] = steps;
  summary["time_step_s"] = dt;
  summary["end_time_s"] = sim->time();
  summary["setup_seconds"] = setup_seconds;
  summary["wall_seconds"] = wall;
  summary["particle_steps_per_second"] =
      wall > 0 ? static_cast<double>(steps) * static_cast<double>(sim->particle_count()) / wall
               : 0.0;
  summary["threads"] = threads;
  summary["version"] = kVersion;
  summary["git_commit"] = kGitCommit;
  summary["restarted"] = options.restart;
  summary["measures"] = quantities_json(measures->summary());
  for (const auto& l : measures->summary_labels()) summary["measures"][l.name] = l.text;
  summary["diagnostics"] = quantities_json(sim->diagnostics());
  write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
  log.line(fmt::format("done: {} steps in {:.3f} s wall ({:.4g} particle-steps/s)", steps, wall,
                       summary["particle_steps_per_second"].get<double>()));
  return result;
}

}  // namespace granflow

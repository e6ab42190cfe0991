#include "granflow/run/run_session.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>

#include "granflow/cases/case_factory.hpp"
#include "granflow/core/version.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/io/digest.hpp"
#include "granflow/parallel/distribute.hpp"
#include "granflow/parallel/mpi_session.hpp"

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

/// The run folder with case.toml (a new run) and the thread count, before the log opens.
int prepare_folder(const Config& cfg, const RunOptions& options) {
  fs::create_directories(options.out_dir / "frames");
  if (options.threads > 0) omp_set_num_threads(options.threads);
  if (!options.restart) write_file_atomic(options.out_dir / "case.toml", cfg.to_toml());
  return omp_get_max_threads();
}

}  // namespace

RunSession::RunSession(const Config& cfg, const RunOptions& options, std::ostream& console)
    : cfg_(cfg),
      options_(options),
      console_(console),
      threads_(prepare_folder(cfg, options)),
      log_(options.out_dir / "log.txt") {
  log_.line(fmt::format("granflow {} ({}) {} case={} method={} threads={} ranks={}", kVersion,
                        kGitCommit, options_.restart ? "restart" : "run", cfg_.string("case.type"),
                        cfg_.string("case.method"), threads_, parallel::mpi_size()));
  const auto setup_start = std::chrono::steady_clock::now();
  // A DEM bed is packed on first use (minutes at full resolution), then read from the cache.
  const fs::path cache = options_.cache_dir.empty()
                             ? options_.out_dir.parent_path() / ".packing-cache"
                             : options_.cache_dir;
  if (options_.show_progress && cfg_.string("case.method") == "dem")
    console_ << fmt::format(
        "granflow: setting up; a new DEM packing is made once and cached in {}\n", cache.string());
  // On several ranks a new DEM bed is packed by bricks (or on rank 0 alone) and read from the
  // cache by bricks.
  PackingShare share;
  share.packer = parallel::mpi_rank() == 0;
  share.wait_for_packer = parallel::wait_for_all_ranks;
  share.reading = parallel::shared_file_reading();
  if (!options_.pack_whole) parallel::share_packing_by_bricks(share);
  sim_ = make_simulation(cfg_, cache.string(), options_.show_progress ? &console_ : nullptr,
                         parallel::mpi_size() > 1 ? &share : nullptr);
  sim_ = parallel::distribute_simulation(std::move(sim_), options_.bricks,
                                         options_.balance);  // itself on 1 rank
  measures_ = make_measures(cfg_);
  outputs_ = std::make_unique<RunOutputs>(options_.out_dir, cfg_, *sim_, *measures_, log_,
                                          digest_hex(cfg_.canonical_text()));
  if (options_.restart) outputs_->resume(console_);
  setup_seconds_ = seconds_since(setup_start);
  log_.line(fmt::format("setup {:.3f} s", setup_seconds_));
  if (options_.show_progress && setup_seconds_ > 5.0)
    console_ << fmt::format("granflow: set up in {:.0f} s\n", setup_seconds_);
  for (const auto& q : sim_->derived_quantities())
    log_.line(fmt::format("derived {} = {:.6g} {} {}", q.name, q.value, q.unit, q.note));
  progress_ = std::make_unique<ProgressReporter>(end_time(), cfg_.real("output.progress_interval"),
                                                 console_, stderr_is_terminal());
  if (!options_.restart) outputs_->output();
  first_step_ = sim_->step_index();
  time_step_ = sim_->time_step();
}

RunSession::~RunSession() = default;

RunStatus RunSession::advance(double until, std::int64_t max_steps,
                              const std::function<bool()>& stop_requested) {
  constexpr int kHealthEvery = 50;
  const double dt = time_step_;
  const auto start = std::chrono::steady_clock::now();
  RunStatus status = RunStatus::Completed;
  for (std::int64_t made = 0; made < max_steps && sim_->time() < until - 0.5 * dt; ++made) {
    const bool stop_at = options_.stop_at >= 0.0 && sim_->time() >= options_.stop_at - 0.5 * dt;
    // On MPI ranks a signal may reach the ranks between different steps: they agree first.
    const bool asked = parallel::any_rank(stop_requested && stop_requested());
    if (stop_at || asked) {
      outputs_->write_checkpoint_now();
      log_.line(fmt::format("{} at t={} step={}", stop_at ? "stopped" : "interrupted", sim_->time(),
                            sim_->step_index()));
      console_ << fmt::format(
          "\ngranflow: {} at t = {:.6g} s (step {}); outputs and checkpoint are in {}.\n"
          "Resume with: granflow run --restart {}\n",
          stop_at ? "stopped as asked (--stop-at)" : "interrupted", sim_->time(),
          sim_->step_index(), out_dir().string(), out_dir().string());
      status = RunStatus::Interrupted;
      break;
    }
    sim_->step();
    if (sim_->step_index() % kHealthEvery == 0) outputs_->check_health();
    if (outputs_->output_due(dt)) outputs_->output();
    if (options_.show_progress) progress_->update(sim_->time(), sim_->step_index());
  }
  wall_seconds_ += seconds_since(start);
  return status;
}

void RunSession::finish_progress() {
  if (options_.show_progress) progress_->finish();
}

nlohmann::json RunSession::measures() const {
  nlohmann::json j = quantities_json(measures_->summary());
  for (const auto& l : measures_->summary_labels()) j[l.name] = l.text;
  return j;
}

std::string RunSession::measures_json() const {
  return measures().dump();
}

std::string RunSession::finish() {
  finished_ = true;
  outputs_->finish(time_step_);
  // summary.json: what ran, how fast, and the case's final measures.
  const std::int64_t steps = sim_->step_index() - first_step_;
  const double wall = wall_seconds_;
  nlohmann::json summary;
  summary["method"] = sim_->method();
  summary["case"] = cfg_.string("case.type");
  summary["dimension"] = sim_->dimension();
  summary["particles"] = sim_->particle_count();
  summary["steps"] = sim_->step_index();
  summary["steps_this_run"] = steps;
  summary["time_step_s"] = time_step_;
  summary["end_time_s"] = sim_->time();
  summary["setup_seconds"] = setup_seconds_;
  summary["wall_seconds"] = wall;
  summary["particle_steps_per_second"] =
      wall > 0 ? static_cast<double>(steps) * static_cast<double>(sim_->particle_count()) / wall
               : 0.0;
  summary["threads"] = threads_;
  summary["mpi_ranks"] = parallel::mpi_size();
  summary["version"] = kVersion;
  summary["git_commit"] = kGitCommit;
  summary["restarted"] = options_.restart;
  summary["surface_definition"] = measures_->surface_definition();
  summary["measures"] = measures();
  summary["diagnostics"] = quantities_json(sim_->diagnostics());
  // The set-up's derived quantities (time step vs its limits; a DEM bed's packing: particles,
  // height, packing fraction, contact number), and the packing's alone under "packing".
  nlohmann::json derived = nlohmann::json::array(), packing = nlohmann::json::object();
  for (const auto& q : sim_->derived_quantities()) {
    const nlohmann::json v = std::isfinite(q.value) ? nlohmann::json(q.value) : nullptr;
    derived.push_back({{"name", q.name}, {"value", v}, {"unit", q.unit}, {"note", q.note}});
    if (q.name.rfind("packing_", 0) == 0) packing[q.name.substr(8)] = v;
  }
  summary["derived_quantities"] = derived;
  if (!packing.empty()) summary["packing"] = packing;
  const std::string text = summary.dump(2) + "\n";
  write_file_atomic(out_dir() / "summary.json", text);
  log_.line(fmt::format("done: {} steps in {:.3f} s wall ({:.4g} particle-steps/s)", steps, wall,
                        summary["particle_steps_per_second"].get<double>()));
  return text;
}

}  // namespace granflow

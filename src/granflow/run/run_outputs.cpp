#include "granflow/run/run_outputs.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <ostream>
#include <utility>

#include "granflow/io/atomic_file.hpp"
#include "granflow/parallel/mpi_session.hpp"

namespace granflow {

namespace fs = std::filesystem;

namespace {

std::string quantities_line(const std::vector<Quantity>& qs) {
  std::string s;
  for (const auto& q : qs)
    s += fmt::format(" {}={:.6g}{}", q.name, q.value,
                     q.unit.empty() || q.unit == "-" ? "" : " " + q.unit);
  return s;
}

}  // namespace

RunOutputs::RunOutputs(const fs::path& dir, const Config& cfg, Simulation& sim,
                       CaseMeasures& measures, RunLog& log, std::string digest)
    : dir_(dir),
      checkpoint_(dir / "checkpoint.bin"),
      sim_(sim),
      measures_(measures),
      log_(log),
      digest_(std::move(digest)),
      interval_(cfg.real("output.interval")),
      checkpoint_interval_(cfg.real("output.checkpoint_interval")),
      frames_(cfg.boolean("output.frames")),
      pieces_(cfg.boolean("output.pieces")),
      last_checkpoint_time_(sim.time()),
      frame_writer_(dir),
      measures_csv_(dir / "measures.csv"),
      surface_csv_(dir / "surface.csv") {}

void RunOutputs::resume(std::ostream& console) {
  const CheckpointInfo expected{sim_.method(), digest_, 0.0, 0};
  const CheckpointInfo info = read_checkpoint(checkpoint_, sim_, expected,
                                              [&](BinaryReader& in) { measures_.load_state(in); });
  measures_csv_.load_up_to(info.time);
  surface_csv_.load_up_to(info.time);
  frame_index_ = measures_csv_.rows();  // one row per output already made
  remove_stale_temporaries(dir_);
  remove_stale_temporaries(dir_ / "frames");
  frame_writer_ = FrameWriter::resume(dir_, info.time);
  last_checkpoint_time_ = sim_.time();
  log_.line(fmt::format("restarted from {} at t={} s step={}", checkpoint_.string(), info.time,
                        info.step));
  console << fmt::format("granflow: restarting {} at t = {:.6g} s (step {})\n", dir_.string(),
                         info.time, info.step);
}

void RunOutputs::check_health() const {
  if (auto problem = sim_.health_problem())  // the same verdict on every rank of an MPI run
    throw CollectiveRunError(
        fmt::format("the run blew up at step {} (t = {:.6g} s): {}. The last good frame "
                    "and checkpoint are in {}",
                    sim_.step_index(), sim_.time(), *problem, dir_.string()));
}

void RunOutputs::write_checkpoint_now() {
  write_checkpoint_to(checkpoint_);
  last_checkpoint_time_ = sim_.time();
}

void RunOutputs::write_checkpoint_to(const fs::path& path) const {
  write_checkpoint(path, sim_,
                   CheckpointInfo{sim_.method(), digest_, sim_.time(), sim_.step_index()},
                   [&](BinaryWriter& out) { measures_.save_state(out); });
}

void RunOutputs::output() {
  // An MPI run's own particles, wherever no rank needs the whole frame for the one .vtp: the
  // frames are written by pieces, streamed to the one .vtp from the pieces, or not written.
  // Where the measures combine the ranks' parts by reductions, no rank then gathers the frame;
  // otherwise rank 0 gathers it for them.
  const bool streamed = frames_ && !pieces_ && sim_.streams_frame() && measures_.reduces();
  std::optional<ParticleFrame> piece =
      frames_ && !pieces_ && !streamed ? std::nullopt : sim_.piece();
  if (piece) piece->time = sim_.time();
  const bool by_pieces = piece && frames_ && !streamed;
  const bool by_reductions = piece && measures_.reduces();
  ParticleFrame frame = by_reductions ? ParticleFrame{} : sim_.particles();
  frame.time = sim_.time();
  check_health();
  // Where the frame is not here (an MPI run's ranks other than 0, which write no files), only
  // the calls that every rank makes together: the reductions, the diagnostics and the
  // checkpoint.
  const bool here = sim_.frame_here();
  FrameMeasures m = by_reductions ? measures_.at_frame(*piece, sim_.ranks())
                    : here        ? measures_.at_frame(frame)
                                  : FrameMeasures{};
  if (here) write_frame_files(frame, m, !by_pieces && !streamed);
  if (streamed)
    frame_writer_.write_streamed(
        sim_.time(), [&](std::ostream& out) { sim_.write_streamed_frame(out, *piece); },
        sim_.walls());
  // The .pvtp lists the arrays of rank 0's piece, which every piece has (an empty one too).
  if (by_pieces)
    frame_writer_.write_piece(*piece, by_reductions ? *piece : frame, parallel::mpi_rank(),
                              parallel::mpi_size(), sim_.walls());
  log_.line(fmt::format("t={:.6g} step={}{}{}", sim_.time(), sim_.step_index(),
                        quantities_line(sim_.diagnostics()), quantities_line(m.values)));
  ++frame_index_;
  if (checkpoint_interval_ <= 0.0 ||
      sim_.time() - last_checkpoint_time_ >= checkpoint_interval_ - 1e-12)
    write_checkpoint_now();
}

void RunOutputs::write_frame_files(const ParticleFrame& frame, const FrameMeasures& m, bool vtp) {
  if (measures_csv_.empty()) {
    std::string header = "time";
    for (const auto& q : m.values) header += "," + q.name;
    measures_csv_.append(header + "\n");
    surface_csv_.append("time,x,y\n");
  }
  std::string row = fmt::format("{:.9g}", sim_.time());
  for (const auto& q : m.values) row += fmt::format(",{:.9g}", q.value);
  measures_csv_.append(row + "\n");
  std::string surf;
  for (std::size_t i = 0; i < m.surface.x.size(); ++i)
    surf += fmt::format("{:.9g},{:.9g},{:.9g}\n", sim_.time(), m.surface.x[i], m.surface.y[i]);
  surface_csv_.append(surf);
  if (frames_ && vtp) frame_writer_.write(frame, sim_.walls());
  measures_csv_.flush();
  surface_csv_.flush();
}

bool RunOutputs::output_due(double dt) const {
  return sim_.time() >= frame_index_ * interval_ - 0.5 * dt;
}

void RunOutputs::finish(double dt) {
  if (frame_index_ == 0 || std::abs((frame_index_ - 1) * interval_ - sim_.time()) > 0.5 * dt)
    output();
  write_checkpoint_now();
  for (const auto& f : measures_.files()) write_file_atomic(dir_ / f.name, f.contents);
}

}  // namespace granflow

#pragma once
// The frames of a run folder: frames/particles_NNNNNN.vtp + frames/walls_NNNNNN.vtp and the
// particles.pvd series that lists them (particles as part 0, walls as part 1).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

#include "granflow/core/frame.hpp"
#include "granflow/io/vtk.hpp"

namespace granflow {

/// "particles_000042.vtp" for ("particles", 42).
std::string frame_file_name(const std::string& stem, std::int64_t index);

class FrameWriter {
 public:
  /// A new series in `run_dir` (frames/ is created; an old particles.pvd is replaced at the
  /// first frame).
  explicit FrameWriter(const std::filesystem::path& run_dir);
  /// Continues the series of an interrupted run: keeps the frames up to `time` (the restart's
  /// checkpoint time) and numbers the next frame after them.
  static FrameWriter resume(const std::filesystem::path& run_dir, double time);

  /// Writes one frame of particles and walls (atomically) and rewrites the series.
  void write(const ParticleFrame& particles, const WallFrame& walls);
  /// Writes one frame whose particles' file `fill` writes (every rank calls it with its own
  /// stream, the others' discarded: a distributed run's frame made from the ranks' pieces, at
  /// `time`), the walls and the series, as write does.
  void write_streamed(double time, const std::function<void(std::ostream&)>& fill,
                      const WallFrame& walls);
  /// One frame in pieces, called by every rank `rank` of `ranks` with its own particles: each
  /// writes frames/particles_NNNNNN/piece_R.vtp; rank 0 also the .pvtp that lists the pieces
  /// and declares the arrays of `layout` (the gathered frame, which has them all even where
  /// rank 0's piece is empty), the walls, and the series, which names the .pvtp.
  void write_piece(const ParticleFrame& piece, const ParticleFrame& layout, int rank, int ranks,
                   const WallFrame& walls);

  std::int64_t frames_written() const { return next_index_; }
  const PvdSeries& series() const { return series_; }

 private:
  FrameWriter(const std::filesystem::path& run_dir, PvdSeries series, std::int64_t next);
  std::filesystem::path run_dir_;
  PvdSeries series_;
  std::int64_t next_index_ = 0;
};

}  // namespace granflow

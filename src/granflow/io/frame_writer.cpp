#include "granflow/io/frame_writer.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "granflow/core/error.hpp"
#include "granflow/io/atomic_file.hpp"

namespace granflow {
namespace {

constexpr int kParticlesPart = 0;
constexpr int kWallsPart = 1;

void make_frames_folder(const std::filesystem::path& run_dir) {
  std::error_code ec;
  std::filesystem::create_directories(run_dir / "frames", ec);
  if (ec) throw RunError("cannot create " + (run_dir / "frames").string() + ": " + ec.message());
}

}  // namespace

std::string frame_file_name(const std::string& stem, std::int64_t index) {
  return fmt::format("{}_{:06d}.vtp", stem, index);
}

FrameWriter::FrameWriter(const std::filesystem::path& run_dir)
    : FrameWriter(run_dir, PvdSeries(run_dir / "particles.pvd"), 0) {}

FrameWriter::FrameWriter(const std::filesystem::path& run_dir, PvdSeries series, std::int64_t next)
    : run_dir_(run_dir), series_(std::move(series)), next_index_(next) {
  make_frames_folder(run_dir_);
}

FrameWriter FrameWriter::resume(const std::filesystem::path& run_dir, double time) {
  PvdSeries series = PvdSeries::load(run_dir / "particles.pvd");
  series.drop_after(time);
  // The next number follows the kept particle frames, so a rewritten frame keeps its name.
  const auto kept =
      std::count_if(series.entries().begin(), series.entries().end(),
                    [](const PvdSeries::Entry& e) { return e.part == kParticlesPart; });
  return FrameWriter(run_dir, std::move(series), static_cast<std::int64_t>(kept));
}

void FrameWriter::write(const ParticleFrame& particles, const WallFrame& walls) {
  write_streamed(
      particles.time, [&](std::ostream& out) { write_vtp_particles(out, particles); }, walls);
}

void FrameWriter::write_streamed(double time, const std::function<void(std::ostream&)>& fill,
                                 const WallFrame& walls) {
  const std::string p = "frames/" + frame_file_name("particles", next_index_);
  const std::string w = "frames/" + frame_file_name("walls", next_index_);
  write_file_atomic_streamed(run_dir_ / p, fill);
  write_file_atomic(run_dir_ / w, vtp_walls(walls));
  series_.add(time, p, kParticlesPart);
  series_.add(time, w, kWallsPart);
  series_.write();
  ++next_index_;
}

void FrameWriter::write_piece(const ParticleFrame& piece, const ParticleFrame& layout, int rank,
                              int ranks, const WallFrame& walls) {
  const std::string stem = fmt::format("particles_{:06d}", next_index_);
  const auto folder = run_dir_ / "frames" / stem;
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw RunError("cannot create " + folder.string() + ": " + ec.message());
  write_own_file_atomic_streamed(folder / fmt::format("piece_{}.vtp", rank),
                                 [&](std::ostream& out) { write_vtp_particles(out, piece); });
  if (rank == 0) {
    std::vector<std::string> sources;
    for (int r = 0; r < ranks; ++r) sources.push_back(fmt::format("{}/piece_{}.vtp", stem, r));
    const std::string p = "frames/" + stem + ".pvtp";
    const std::string w = "frames/" + frame_file_name("walls", next_index_);
    write_file_atomic(run_dir_ / p, pvtp_particles(layout, sources));
    write_file_atomic(run_dir_ / w, vtp_walls(walls));
    series_.add(piece.time, p, kParticlesPart);
    series_.add(piece.time, w, kWallsPart);
    series_.write();
  }
  ++next_index_;
}

}  // namespace granflow

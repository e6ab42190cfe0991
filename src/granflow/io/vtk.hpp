#pragma once
// VTK XML output that ParaView opens: particles and walls as .vtp, a .pvd time series.
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "granflow/core/frame.hpp"

namespace granflow {

/// A VTK XML PolyData document of the particles: points, one vertex cell each, every field.
std::string vtp_particles(const ParticleFrame& frame);
/// The same document written to `out` as it is made (its text never held whole).
void write_vtp_particles(std::ostream& out, const ParticleFrame& frame);

/// A particle frame whose arrays are made in parts as they are written (a distributed run's,
/// a window of ids at a time, every rank taking part): `layout` names its fields and their
/// components (values empty), `size` counts its particles, `extents` says whether it has
/// half-extents, and parts(array, put) calls put(values, n) for each part of the array in
/// order: "Points" (3 values per particle), "extent", or a field's name.
struct StreamedFrame {
  double time = 0.0;
  std::size_t size = 0;
  bool extents = false;
  std::vector<Field> layout;
  std::function<void(const std::string&, const std::function<void(const double*, std::size_t)>&)>
      parts;
};
/// vtp_particles' document of a streamed frame, the same bytes as of the frame held whole.
void write_vtp_particles(std::ostream& out, const StreamedFrame& frame);
/// The StreamedFrame of `frame` without its parts: its time, size, whether it has half-extents,
/// and its fields' names and components.
StreamedFrame streamed_layout(const ParticleFrame& frame);
/// Where the values of one of `frame`'s arrays as StreamedFrame::parts names them ("Points",
/// "extent" or a field's name) start, and how many there are per particle.
struct FrameArray {
  const double* values;
  std::size_t width;
};
FrameArray frame_array(const ParticleFrame& frame, const std::string& array);
/// A VTK XML parallel PolyData document (.pvtp) of a frame written in pieces, each a
/// vtp_particles file (`sources`: their paths relative to the .pvtp), whose arrays are those of
/// `layout` (any of the pieces).
std::string pvtp_particles(const ParticleFrame& layout, const std::vector<std::string>& sources);
/// A VTK XML PolyData document of the walls (lines in 2D, polygons in 3D).
std::string vtp_walls(const WallFrame& walls);

/// A ParaView collection (.pvd) of time steps; write() rewrites it atomically, so call it after
/// each addition and a crash leaves the series as it was at the last frame.
/// Parts: datasets of one time step with different part numbers are shown together (ParaView
/// makes them blocks of one multiblock dataset), e.g. particles as part 0 and walls as part 1.
class PvdSeries {
 public:
  struct Entry {
    double time;
    std::string file;
    int part;
  };

  explicit PvdSeries(std::filesystem::path path) : path_(std::move(path)) {}
  /// The series in an existing .pvd written by write() (empty if the file does not exist),
  /// so that a restarted run continues it. Throws RunError if the file is not a collection.
  static PvdSeries load(const std::filesystem::path& path);

  /// Adds a dataset (path relative to the .pvd's folder) at `time`; part numbers group files.
  void add(double time, const std::string& file, int part = 0);
  /// Forgets the entries later than `time` (frames a restart from a checkpoint at `time` will
  /// write again).
  void drop_after(double time);
  void write() const;

  const std::filesystem::path& path() const { return path_; }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::filesystem::path path_;
  std::vector<Entry> entries_;
};

}  // namespace granflow

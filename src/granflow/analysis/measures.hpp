#pragma once
// Per-case measures (PHYSICS.md §4) computed on frames during a run or on saved frames.
// Keys, units and sign conventions: docs/measures.md.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "granflow/analysis/profile.hpp"
#include "granflow/core/binary_io.hpp"
#include "granflow/core/frame.hpp"
#include "granflow/core/rank_reduction.hpp"
#include "granflow/core/simulation.hpp"

namespace granflow {

struct FrameMeasures {
  std::vector<Quantity> values;  // e.g. runout_m, height_at_wall_m, deposit_area_m2, ...
  Profile surface;               // free surface S(x) at this time (drum: in the drum frame)
};

/// A named word of the summary, e.g. regime = "rolling".
struct Label {
  std::string name;
  std::string text;
};

/// A file the measures want in the run folder: name relative to it, and its text.
struct OutputFile {
  std::string name;
  std::string contents;
};

/// Accumulates measures over the output frames of one run.
class CaseMeasures {
 public:
  virtual ~CaseMeasures() = default;
  /// Measures at this frame (one CSV row); also accumulates what the summary needs. Every call
  /// returns the same keys in the same order (NaN where a value cannot be computed). `part` is
  /// the whole frame, or, where reduces() holds, this process's part of it, which `ranks`
  /// combines with the others' (every process calls it at once and gets the same measures).
  virtual FrameMeasures at_frame(const ParticleFrame& part, const RankReduction& ranks) = 0;
  FrameMeasures at_frame(const ParticleFrame& frame) { return at_frame(frame, whole_system()); }
  /// Whether at_frame can take the parts of a frame spread over processes. Default: no, it
  /// needs the whole frame.
  virtual bool reduces() const { return false; }
  /// The final measures for summary.json, under the documented stable keys.
  virtual std::vector<Quantity> summary() const = 0;
  /// Words the summary gives beside its numbers (the drum's regime and why), written into
  /// summary.json's "measures" as strings. Default: none.
  virtual std::vector<Label> summary_labels() const { return {}; }
  /// Extra files for the run folder, computed from all frames so far (call after the last
  /// frame; the drum's time-averaged surface and velocity grid). Default: none.
  virtual std::vector<OutputFile> files() const { return {}; }
  /// Which free surface the measures use ("coarse_grained" or "bins"; docs/measures.md).
  virtual std::string surface_definition() const { return "bins"; }
  /// What has been accumulated over the frames so far, for the run's checkpoint: a restart
  /// that loads it continues the time averages as if the run had not stopped.
  virtual void save_state(BinaryWriter& out) const = 0;
  virtual void load_state(BinaryReader& in) = 0;
};

/// The free surface's definition (docs/measures.md): the coarse-grained volume fraction's
/// half-bulk level, or the highest particle top per bin.
enum class SurfaceDefinition { coarse_grained, bins };

struct ColumnMeasureSettings {
  SurfaceDefinition surface = SurfaceDefinition::coarse_grained;
  double coarse_graining_width = 0.005;  // w (m) of the coarse-grained surface
  double bin_width = 0.0;                // > 0; 0: the first frame's smallest particle diameter
  double threshold = 0.002;              // run-out threshold height
  double wall_x = 0.0;                   // back wall position
  double x_max = 0.6;                    // floor end
  std::optional<Profile> reference;      // for discrepancy_cm2
  double runout_gap = 0.0;  // gap that detaches grains from the deposit; 0: 2 × largest diameter
};

struct DrumMeasureSettings {
  double bin_width = 0.0;  // 0: the first frame's smallest particle diameter
  double radius = 0.125;
  double angular_velocity = 0.0;  // rad/s, counter-clockwise positive
  double fill_fraction = 0.2;
  double fit_fraction = 0.5;           // middle part of the surface's x extent fitted for the angle
  double equilibrium_window = 0.5;     // s: the angle must stay within the tolerance this long
  double equilibrium_tolerance = 2.0;  // deg
  double velocity_cell = 0.0;          // velocity grid cell (m); 0: drum diameter / 25
};

std::unique_ptr<CaseMeasures> make_column_measures(const ColumnMeasureSettings& s);
std::unique_ptr<CaseMeasures> make_drum_measures(const DrumMeasureSettings& s);

}  // namespace granflow

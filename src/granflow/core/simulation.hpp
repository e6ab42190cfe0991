#pragma once
// The interface between the run driver and a method (DEM or SPH). Virtual at this level only:
// one call per step, never inside a particle loop.
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "granflow/core/binary_io.hpp"
#include "granflow/core/frame.hpp"
#include "granflow/core/rank_reduction.hpp"
#include "granflow/core/shared_file_reading.hpp"

namespace granflow {

/// A named number for logs, `granflow check` and summary.json.
struct Quantity {
  std::string name;
  double value;
  std::string unit;
  std::string note;  // e.g. "Δt / Hertz contact time = 0.02"
};

class Simulation {
 public:
  virtual ~Simulation() = default;

  virtual std::string method() const = 0;  // "dem" or "sph"
  virtual int dimension() const = 0;
  virtual std::size_t particle_count() const = 0;
  virtual double time() const = 0;
  virtual std::int64_t step_index() const = 0;
  virtual double time_step() const = 0;

  /// Advances one time step.
  virtual void step() = 0;

  virtual ParticleFrame particles() const = 0;
  /// Whether particles() gives the whole frame in this process: not on the ranks other than 0
  /// of an MPI run that gathers each frame on rank 0 only (their frame is empty). Every rank
  /// calls particles() at the same points all the same.
  virtual bool frame_here() const { return true; }
  /// This process's own particles of a frame, where a distributed run writes its frames by
  /// pieces (a DEM run over bricks, output.pieces); none elsewhere.
  virtual std::optional<ParticleFrame> piece() const { return std::nullopt; }
  /// Whether write_streamed_frame writes the whole frame from the processes' pieces without
  /// gathering it (a DEM run over bricks); else the frame is particles().
  virtual bool streams_frame() const { return false; }
  /// Writes the whole frame's .vtp to `out` (write_vtp_particles), made from every process's
  /// `piece` a window of ids at a time, with every rank taking part (the others' `out` is
  /// discarded). Only where streams_frame.
  virtual void write_streamed_frame(std::ostream& /*out*/, const ParticleFrame& /*piece*/) const {}
  /// Combines what each process computes from its piece into the whole system's (the measures
  /// of a run by pieces); the plain run's leaves the values as they are.
  virtual const RankReduction& ranks() const { return whole_system(); }
  /// How its processes read a checkpoint that each of them loads whole (the first reads the
  /// disk, the others what it passes on); null for a plain run, which reads its files itself.
  virtual const SharedFileReading* shared_reading() const { return nullptr; }
  virtual WallFrame walls() const = 0;

  /// Derived quantities for `granflow check` (masses, time step vs stability limits, ...).
  virtual std::vector<Quantity> derived_quantities() const = 0;
  /// Run diagnostics for the log (energies, contact count, maximum overlap, ...).
  virtual std::vector<Quantity> diagnostics() const = 0;
  /// A description of the first non-finite or absurd value (blow-up), or nothing if healthy.
  virtual std::optional<std::string> health_problem() const = 0;

  /// Every piece of state needed to continue the run bit for bit.
  virtual void save_state(BinaryWriter& out) const = 0;
  virtual void load_state(BinaryReader& in) = 0;
};

}  // namespace granflow

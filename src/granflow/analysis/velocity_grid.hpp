#pragma once
// The particle velocity field averaged on a regular grid (the drum's velocity map).
#include <string>
#include <vector>

#include "granflow/core/binary_io.hpp"
#include "granflow/core/frame.hpp"
#include "granflow/core/rank_reduction.hpp"

namespace granflow {

/// Sums of the in-plane velocity of the particles whose centre lies in each cell; adding grids
/// accumulates frames (particle-weighted time average).
struct VelocityGrid {
  double x_min = 0.0, y_min = 0.0, cell = 0.0;
  int nx = 0, ny = 0;
  std::vector<double> sum_vx, sum_vy, sum_speed;  // row-major, index ix + nx·iy
  std::vector<long> count;

  VelocityGrid() = default;
  /// Throws InputError for cell <= 0 or an empty box.
  VelocityGrid(double x_min, double x_max, double y_min, double y_max, double cell);
  /// Adds the frame's particles (needs the "velocity" field; a frame without it adds nothing),
  /// those of every process's part of it combined by `ranks`.
  void add(const ParticleFrame& frame, const RankReduction& ranks = whole_system());
  void add(const VelocityGrid& other);  // same layout required
  /// Layout and sums, for the run's checkpoint; load throws RunError on inconsistent sizes.
  void save_state(BinaryWriter& out) const;
  void load_state(BinaryReader& in);
};

/// CSV: x_m,y_m (cell centre),count,vx_m_s,vy_m_s,speed_m_s (mean of |v|), for cells with
/// particles; a `#` header line explains the columns.
std::string velocity_grid_csv(const VelocityGrid& grid);

}  // namespace granflow

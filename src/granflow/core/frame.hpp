#pragma once
// A method-neutral picture of the state at one time: what output and analysis read.
#include <array>
#include <string>
#include <vector>

namespace granflow {

/// One per-particle field: `components` values per particle (1 scalar, 3 vector, 6 symmetric
/// tensor xx,yy,zz,xy,yz,xz as VTK expects), stored particle-major.
struct Field {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

struct ParticleFrame {
  int dimension = 2;
  double time = 0.0;
  std::vector<std::array<double, 3>> positions;  // z = 0 in 2D
  /// The half-extent of each particle above its centre (DEM: radius; SPH: Δy/2). The free
  /// surface (PHYSICS.md §4) is the highest y + extent in each bin.
  std::vector<double> extents;
  /// The half-width of each particle in x where it differs from `extents` (an SPH lattice with
  /// Δx ≠ Δy: Δx/2); empty: the same as `extents`. The surface bins use it for the x cover.
  std::vector<double> half_widths;
  /// The solid area (2D, m² per unit depth) or volume (3D, m³) each particle stands for, where
  /// the method knows it (SPH: m/ρ); empty: from `extents` as a disk or sphere (DEM). The
  /// coarse-grained surface spreads it (docs/measures.md).
  std::vector<double> volumes;
  std::vector<Field> fields;  // velocity, id, stress, ... by name

  std::size_t size() const { return positions.size(); }
  const Field* find(const std::string& name) const {
    for (const auto& f : fields)
      if (f.name == name) return &f;
    return nullptr;
  }
};

/// Walls for output: line segments (2D) or polygons (3D), as points and index lists.
struct WallFrame {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<int>> cells;  // each a polyline (2D) or polygon (3D) over `points`
  bool polygons = false;                // true: cells are polygons; false: polylines
};

}  // namespace granflow

#pragma once
// Helpers for the DEM verification tests: small systems built directly on DemSystem.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "granflow/dem/dem_system.hpp"
#include "granflow/dem/restitution.hpp"

namespace granflow::dem::test {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Asserts that two systems hold bit-identical positions (and velocities, unless
/// positions_only), particle by particle in storage order. Call through
/// ASSERT_NO_FATAL_FAILURE to stop the test at the first difference.
template <int D>
void expect_identical_state(const DemSystem<D>& a, const DemSystem<D>& b,
                            bool positions_only = false) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < D; ++k) {
      ASSERT_EQ(a.particles().x[i][k], b.particles().x[i][k]) << "particle " << i;
      if (!positions_only) {
        ASSERT_EQ(a.particles().v[i][k], b.particles().v[i][k]) << "particle " << i;
      }
    }
}

template <int D>
inline Vec<D> v(double x, double y, double z = 0.0) {
  Vec<D> r{};
  r[0] = x;
  r[1] = y;
  if constexpr (D == 3) r[2] = z;
  return r;
}

/// Frictional contact settings: sliding friction μ, rolling friction μ_r, damping from the
/// restitution coefficient e (exact mapping).
inline ContactSettings frictional_contacts(double mu, double mu_r, double e) {
  ContactSettings c;
  c.friction = mu;
  c.rolling_friction = mu_r;
  c.beta = beta_from_restitution(e, "exact");
  return c;
}

/// A 3D system of superquadric grains (`grain` scaled by each radius) or spheres, one thread.
inline DemSystem<3> grain_system(bool shaped, const Superquadric& grain, const ContactSettings& c,
                                 double dt, ListMode list = ListMode::Half) {
  DemSettings<3> s;
  s.time_step = dt;
  s.threads = 1;
  s.skin = 1e-4;
  s.list = list;
  s.shaped = shaped;
  s.grain = grain;
  DemSystem<3> sys(s);
  sys.add_material({1e8, 0.3, 2500});
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, {kInf, 0.0, 0.0}, c);
  return sys;
}

/// A system with one material, the given contact settings for pairs and walls.
template <int D>
inline DemSystem<D> make_system(const Material& m, const ContactSettings& c, double dt,
                                const Material& wall = {kInf, 0.0, 0.0},
                                NormalModel law = NormalModel::Hertz,
                                ListMode list = ListMode::Half, int threads = 1) {
  DemSettings<D> s;
  s.time_step = dt;
  s.normal = law;
  s.list = list;
  s.threads = threads;
  s.parallel_min_particles = 0;  // small test systems still exercise the threaded paths
  s.skin = 1e-4;
  DemSystem<D> sys(s);
  sys.add_material(m);
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, wall, c);
  return sys;
}

/// A floor plane y = 0 (normal +y), plus optional planes.
template <int D>
inline WallSet<D> floor_walls() {
  WallSet<D> w;
  PlaneWall<D> f;
  f.name = "floor";
  f.point = Vec<D>{};
  f.normal = v<D>(0, 1);
  w.add_plane(f);
  return w;
}

/// Reads the numeric rows of a reference CSV (lines starting with '#' and the header skipped).
inline std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      try {
        row.push_back(std::stod(cell));
      } catch (...) {
        row.push_back(std::nan(""));
      }
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace granflow::dem::test

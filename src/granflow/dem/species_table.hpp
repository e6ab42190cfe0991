#pragma once
// Particles with the same radius, mass, rolling inertia and material are one species (a
// mixture of a few diameters has a few): per particle an index into a small table of the pair
// constants of every two species, so the pair loop reads them instead of dividing per contact.
// Each entry holds the same expressions of the same values as pair_constants: bit-identical.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granflow/dem/contact/rot_ops.hpp"

namespace granflow::dem {

/// R*, m* and the rolling inertia I_r of two particles of radii, masses and 1/(I + mR²)
/// (PHYSICS.md §1 Effective properties).
GRANFLOW_DEM_INLINE void pair_constants(double ri, double rj, double mi, double mj,
                                        double inv_roll_i, double inv_roll_j, double& r_eff,
                                        double& m_eff, double& i_r) {
  r_eff = ri * rj / (ri + rj);
  m_eff = mi * mj / (mi + mj);
  i_r = 1.0 / (inv_roll_i + inv_roll_j);
}

/// The constants of one pair of species.
struct SpeciesPair {
  double rs = 0.0, r_eff = 0.0, m_eff = 0.0, i_r = 0.0;  // R_i + R_j, R*, m*, I_r
  std::size_t pair_index = 0;  // material pair: mat_i × materials + mat_j
};

class SpeciesTable {
 public:
  /// Beyond this many species the table is not used (the pair loop computes per contact).
  static constexpr std::size_t kMaxSpecies = 64;

  /// The species of each particle, and the table when new ones appear. The table is kept by
  /// value: after a reorder each particle is looked up in it (on `threads` threads), and it is
  /// made anew only when a particle matches none of its species.
  void update(const std::vector<double>& r, const std::vector<double>& m,
              const std::vector<double>& inv_roll, const std::vector<std::uint8_t>& mat,
              std::size_t materials, int threads);
  /// Whether the table covers the n particles (else per-contact constants).
  bool active(std::size_t n) const { return count_ > 0 && species_.size() == n; }
  std::size_t count() const { return count_; }
  /// The row of particle i's species in the table: pair(row_of(i), j) is the pair (i, j).
  GRANFLOW_DEM_INLINE std::size_t row_of(std::size_t i) const { return species_[i] * count_; }
  GRANFLOW_DEM_INLINE const SpeciesPair& pair(std::size_t row, std::size_t j) const {
    return pairs_[row + species_[j]];
  }
  std::size_t memory_bytes() const;

 private:
  struct Key {
    double r, m, inv_roll;
    std::uint8_t mat;
    bool operator==(const Key&) const = default;
  };
  std::vector<std::uint8_t> species_;
  std::vector<SpeciesPair> pairs_;
  std::vector<Key> keys_;  // species s: the particles equal to keys_[s]
  std::size_t count_ = 0, materials_ = 0;
};

}  // namespace granflow::dem

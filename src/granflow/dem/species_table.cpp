#include "granflow/dem/species_table.hpp"

#include <omp.h>

namespace granflow::dem {

void SpeciesTable::update(const std::vector<double>& r, const std::vector<double>& m,
                          const std::vector<double>& inv_roll, const std::vector<std::uint8_t>& mat,
                          std::size_t materials, int threads) {
  const std::size_t n = r.size();
  const auto ni = static_cast<std::int64_t>(n);
  auto key_of = [&](std::size_t i) { return Key{r[i], m[i], inv_roll[i], mat[i]}; };
  auto find = [&](std::size_t i) {
    const Key k = key_of(i);
    std::size_t s = 0;
    while (s < keys_.size() && !(keys_[s] == k)) ++s;
    return s;
  };
  species_.resize(n);
  int unknown = count_ == 0 || materials_ != materials;
  if (!unknown) {
#pragma omp parallel for num_threads(threads) reduction(| : unknown) schedule(static)
    for (std::int64_t i = 0; i < ni; ++i) {
      const std::size_t s = find(i);
      if (s == keys_.size())
        unknown = 1;
      else
        species_[i] = static_cast<std::uint8_t>(s);
    }
    if (!unknown) return;
  }
  keys_.clear();
  count_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t s = find(i);
    if (s == keys_.size()) {
      if (keys_.size() == kMaxSpecies) return;  // count_ = 0: not used
      keys_.push_back(key_of(i));
    }
    species_[i] = static_cast<std::uint8_t>(s);
  }
  count_ = keys_.size();
  materials_ = materials;
  pairs_.resize(count_ * count_);
  for (std::size_t a = 0; a < count_; ++a)
    for (std::size_t b = 0; b < count_; ++b) {
      SpeciesPair& sp = pairs_[a * count_ + b];
      const Key& i = keys_[a];
      const Key& j = keys_[b];
      sp.rs = i.r + j.r;
      pair_constants(i.r, j.r, i.m, j.m, i.inv_roll, j.inv_roll, sp.r_eff, sp.m_eff, sp.i_r);
      sp.pair_index = i.mat * materials + j.mat;
    }
}

std::size_t SpeciesTable::memory_bytes() const {
  return species_.capacity() * sizeof(species_[0]) + pairs_.capacity() * sizeof(pairs_[0]) +
         keys_.capacity() * sizeof(keys_[0]);
}

}  // namespace granflow::dem

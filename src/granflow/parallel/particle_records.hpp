#pragma once
// Particles as byte records, for sending them between ranks: the fields of Particles (all of
// them, through for_each_field), and a whole particle as it migrates or is gathered: fields,
// wall histories and every pair history it takes part in, seen from it.
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "granflow/dem/dem_system.hpp"

namespace granflow::parallel {

template <class T>
void put(std::vector<char>& b, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const auto* p = reinterpret_cast<const char*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
template <class T>
T take(const char*& at) {
  T v;
  std::memcpy(&v, at, sizeof(T));
  at += sizeof(T);
  return v;
}

/// Particle i's fields appended to b; take_fields appends a particle read from `at` to p.
template <int D>
void put_fields(std::vector<char>& b, const dem::Particles<D>& p, std::size_t i) {
  p.for_each_field([&](const auto& a) { put(b, a[i]); });
}
template <int D>
void take_fields(const char*& at, dem::Particles<D>& p) {
  p.for_each_field(
      [&](auto& a) { a.push_back(take<typename std::decay_t<decltype(a)>::value_type>(at)); });
}
/// The bytes of one particle's fields.
template <int D>
std::size_t fields_bytes() {
  std::size_t n = 0;
  dem::Particles<D> p;
  p.for_each_field(
      [&](const auto& a) { n += sizeof(typename std::decay_t<decltype(a)>::value_type); });
  return n;
}
/// Appends the particles `index` of `from` to `to`, in that order: field by field, so that a
/// migration or a gather copies each array in one pass.
template <int D>
void append_fields(const dem::Particles<D>& from, const std::vector<std::uint32_t>& index,
                   dem::Particles<D>& to) {
  std::vector<const void*> src;
  from.for_each_field([&](const auto& a) { src.push_back(&a); });
  std::size_t k = 0;
  to.for_each_field([&](auto& a) {
    const auto& f = *static_cast<const std::remove_reference_t<decltype(a)>*>(src[k++]);
    a.reserve(a.size() + index.size());
    for (std::uint32_t i : index) a.push_back(f[i]);
  });
}
/// Keeps the particles `index` (increasing) of p, in that order, in place: the rest dropped.
template <int D>
void keep_fields(dem::Particles<D>& p, const std::vector<std::uint32_t>& index) {
  p.for_each_field([&](auto& a) {
    for (std::size_t k = 0; k < index.size(); ++k) a[k] = a[index[k]];
    a.resize(index.size());
  });
}
/// Reserves room in p for `more` particles beyond its size (exactly, not by doubling).
template <int D>
void reserve_more(dem::Particles<D>& p, std::size_t more) {
  p.for_each_field([&](auto& a) { a.reserve(a.size() + more); });
}
/// Appends the pair-history rows `index` of `from` to `to` (one row each, in that order).
template <int D>
void append_pairs(const dem::PairHistories<D>& from, const std::vector<std::uint32_t>& index,
                  dem::PairHistories<D>& to) {
  const bool warm = !from.warm.empty();
  for (std::uint32_t i : index) {
    const std::uint32_t b = from.offsets[i], e = from.offsets[i + 1];
    to.partner.insert(to.partner.end(), from.partner.begin() + b, from.partner.begin() + e);
    to.hist.insert(to.hist.end(), from.hist.begin() + b, from.hist.begin() + e);
    if (warm) to.warm.insert(to.warm.end(), from.warm.begin() + b, from.warm.begin() + e);
    to.offsets.push_back(static_cast<std::uint32_t>(to.partner.size()));
  }
}

/// Owned particle i of `s` whole (fields, wall histories, its pairs in `pairs`) appended to b.
template <int D>
void put_particle(std::vector<char>& b, const dem::DemSystem<D>& s,
                  const dem::PairHistories<D>& pairs, std::size_t i) {
  put_fields(b, s.particles(), i);
  const dem::ContactHistory<D>* wh = s.wall_histories(i);
  for (int w = 0; w < s.walls().count(); ++w) put(b, wh[w]);
  put(b, pairs.offsets[i + 1] - pairs.offsets[i]);
  for (std::uint32_t k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
    put(b, pairs.partner[k]);
    put(b, pairs.hist[k]);
    if (s.shaped()) put(b, pairs.warm[k]);
  }
}
/// How many particles and pair histories the records of put_particle in [at, end) hold.
template <int D>
void count_particles(const char* at, const char* end, int walls_per_particle, bool warm,
                     std::size_t& particles, std::size_t& pairs) {
  const std::size_t pair_bytes =
      sizeof(std::uint32_t) + sizeof(dem::ContactHistory<D>) + (warm ? sizeof(dem::WarmStart) : 0);
  particles = pairs = 0;
  while (at < end) {
    at += fields_bytes<D>() + walls_per_particle * sizeof(dem::ContactHistory<D>);
    const auto n = take<std::uint32_t>(at);
    at += n * pair_bytes;
    ++particles;
    pairs += n;
  }
}
/// A particle of put_particle read from `at` and appended to p, walls and pairs (`walls`
/// wall histories each, warm starts if `warm`).
template <int D>
void take_particle(const char*& at, int walls_per_particle, bool warm, dem::Particles<D>& p,
                   std::vector<dem::ContactHistory<D>>& walls, dem::PairHistories<D>& pairs) {
  take_fields(at, p);
  for (int w = 0; w < walls_per_particle; ++w) walls.push_back(take<dem::ContactHistory<D>>(at));
  const auto n = take<std::uint32_t>(at);
  for (std::uint32_t k = 0; k < n; ++k) {
    pairs.partner.push_back(take<std::uint32_t>(at));
    pairs.hist.push_back(take<dem::ContactHistory<D>>(at));
    if (warm) pairs.warm.push_back(take<dem::WarmStart>(at));
  }
  pairs.offsets.push_back(static_cast<std::uint32_t>(pairs.partner.size()));
}

}  // namespace granflow::parallel

#include "granflow/dem/dem_system.hpp"

#include <fmt/format.h>

#include <atomic>
#include <bit>
#include <chrono>
#include <cstddef>
#include <numeric>
#include <tuple>
#include <type_traits>
#include <utility>

#include "granflow/core/error.hpp"
#include "granflow/dem/contact/contact_lanes.hpp"

namespace granflow::dem {

namespace {
// PHYSICS.md §1 Effective properties (an infinite modulus contributes nothing).
double inv_e(const Material& m) {
  return std::isinf(m.youngs_modulus)
             ? 0.0
             : (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
}
}  // namespace

double effective_youngs_modulus(const Material& a, const Material& b) {
  return 1.0 / (inv_e(a) + inv_e(b));
}

PairParams make_pair_params(const Material& a, const Material& b, const ContactSettings& s) {
  auto inv_g = [](const Material& m) {
    return std::isinf(m.youngs_modulus)
               ? 0.0
               : 2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus;
  };
  const double e_star = effective_youngs_modulus(a, b);
  const double g_star = 1.0 / (inv_g(a) + inv_g(b));
  PairParams p;
  [&]<std::size_t... I>(std::index_sequence<I...>) {  // each law of the table makes its own
    ((std::get<I>(p.normal) = std::tuple_element_t<I, NormalLaws>::make_params(e_star, g_star, s)),
     ...);
  }
  (std::make_index_sequence<kNormalLawCount>{});
  p.tangential.mu = s.friction;
  p.rolling.mu_r = s.rolling_friction;
  p.rolling.eta_r = s.rolling_damping;
  return p;
}

template <int D>
void DemSystem<D>::remove_if_not(const std::vector<bool>& keep) {
  const int nw = walls_.count();
  std::size_t k = 0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (!keep[i]) continue;
    p_.for_each_field([&](auto& a) { a[k] = a[i]; });
    for (int w = 0; w < nw; ++w) wall_hist_[k * nw + w] = wall_hist_[i * nw + w];
    ++k;
  }
  p_.for_each_field([&](auto& a) { a.resize(k); });
  wall_hist_.resize(k * nw);
  list_.clear();
  invalidate();
}

template <int D>
void DemSystem<D>::step() {
  if (!forces_valid_) {
    rebuild();
    compute_forces(false);
  }
  const double dt = s_.time_step;
  const auto n = static_cast<std::int64_t>(p_.size());
  const double half_skin2 = 0.25 * s_.skin * s_.skin;
  const bool periodic = s_.periodic.any();
  const bool turn = shaped();  // orientations matter (and are integrated) for shaped grains
  const auto no = static_cast<std::int64_t>(owned());  // ghosts' states come from their owners
  int moved = 0;
  // Half kick and drift (velocity Verlet, PHYSICS.md §1), and the displacement check; on
  // periodic axes the drift wraps the position and the displacement is the minimum image.
#pragma omp parallel for num_threads(threads()) reduction(| : moved) schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    half_kick(i, turn);  // 3D shaped grains turn here (rigid_kick)
    if constexpr (D == 2)
      if (turn) p_.q[i] += p_.w[i] * dt;
    if (periodic) {
      s_.periodic.drift(p_.x[i], p_.v[i] * dt);
      if (list_valid_ && i < no && norm2(separation(p_.x[i], x_build_[i])) > half_skin2) moved = 1;
    } else {
      p_.x[i] += p_.v[i] * dt;
      if (list_valid_ && i < no && norm2(p_.x[i] - x_build_[i]) > half_skin2) moved = 1;
    }
    if constexpr (D == 3)
      if (turn && list_valid_ && i < no && surface_moved(i) > 0.5 * s_.skin) moved = 1;
  }
  time_ += dt;
  turns_valid_ = false;
  bool build = moved || !list_valid_;
  if (link_) build = link_->after_drift(*this, build);
  if (build) rebuild();
  // The second half kick; the threaded force loops do it themselves, particle by particle as
  // each force is complete (one parallel region less per step, the same arithmetic).
  if (!compute_forces(true)) {
    // A domain decomposition's list build may have changed the particles here.
    const auto m = static_cast<std::int64_t>(p_.size());
#pragma omp parallel for num_threads(threads()) schedule(static)
    for (std::int64_t i = 0; i < m; ++i) half_kick(i);
  }
  ++step_;
}

/// a[k] ← a[perm[k]], through `scratch` (bytes, reused for arrays of any trivial type).
template <class T>
static void permute(std::vector<T>& a, const std::vector<std::uint32_t>& perm,
                    std::vector<std::byte>& scratch) {
  static_assert(std::is_trivially_copyable_v<T>);
  scratch.resize(perm.size() * sizeof(T));
  T* tmp = reinterpret_cast<T*>(scratch.data());  // operator new's alignment suffices
  for (std::size_t k = 0; k < perm.size(); ++k) tmp[k] = a[perm[k]];
  std::copy(tmp, tmp + perm.size(), a.begin());
}

template <int D>
void DemSystem<D>::reorder() {
  // Locality: particles sorted by cell (PHYSICS-independent; ids stay stable).
  double rmax = 0.0;
  for (double r : p_.r) rmax = std::max(rmax, r);
  grid_.build(p_.x, pair_reach(rmax, rmax, reach_factor()) + s_.skin, s_.periodic);
  // For the half list on several threads, layers across the longest axis: a row's partners
  // then lie within about one layer of later rows, which keeps the chunks' halos small
  // (update_chunks). Otherwise the grid's order, a little faster on one thread (and the full
  // list then sums in the same order on any number of threads).
  if (threads() > 1 && s_.list == ListMode::Half) {
    grid_.points_in_layer_order(perm_);
  } else {
    const auto& order = grid_.points_in_cell_order();
    perm_.assign(order.begin(), order.end());
  }
  p_.for_each_field([&](auto& a) { permute(a, perm_, scratch_); });
  turns_valid_ = false;
  const int nw = walls_.count();
  scratch_h_.resize(wall_hist_.size());
  for (std::size_t k = 0; k < perm_.size(); ++k)
    for (int w = 0; w < nw; ++w) scratch_h_[k * nw + w] = wall_hist_[perm_[k] * nw + w];
  wall_hist_.swap(scratch_h_);
  prev_index_.assign(perm_.begin(), perm_.end());
}

template <int D>
void DemSystem<D>::rebuild() {
  if (link_) {
    link_->rebuild(*this);
    return;
  }
  const std::size_t n = p_.size();
  list_.retire(n);
  if (s_.periodic.any()) {
    check_periodic_lengths();
    for (auto& x : p_.x) s_.periodic.wrap(x);  // set-up or loaded positions outside the box
  }
  const bool do_reorder =
      force_reorder_ || (s_.reorder_interval > 0 && builds_ % s_.reorder_interval == 0);
  force_reorder_ = false;
  if (do_reorder) {
    reorder();
  } else {
    prev_index_.resize(n);
    std::iota(prev_index_.begin(), prev_index_.end(), 0u);
  }
  build_list();
}

template <int D>
void DemSystem<D>::build_list() {
  const std::size_t n = p_.size();
  double rmax = 0.0;
  for (double r : p_.r) rmax = std::max(rmax, r);
  const double reach = reach_factor();
  grid_.build(p_.x, pair_reach(rmax, rmax, reach) + s_.skin, s_.periodic);
  const bool half = s_.list == ListMode::Half;
  const double skin = s_.skin;
  const std::size_t no = owned();
  // Calls f(j) for each list partner j of i: within R_i + R_j + skin, each pair once (half) or
  // in both rows (full); ghosts have no row.
  // 3D shaped grains: a pair within its bounding spheres' reach enters the list only if the
  // grains' bounding boxes, each enlarged by skin/2, overlap (first their world-axis boxes, then
  // the oriented ones); until the next build no surface point moves more than skin/2
  // (surface_moved), so a pair left out cannot touch.
  const bool boxes = D == 3 && shaped();
  if constexpr (D == 3) {
    if (boxes) {
      build_shape_.resize(n);
      build_extent_.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        build_shape_[i] = grain_shape(p_.r[i]);
        const Mat3 m = quaternion_of(p_.q[i]).to_matrix();
        const Superquadric& g = build_shape_[i];
        for (int k = 0; k < 3; ++k)
          build_extent_[i][k] = g.a * std::abs(m[k][0]) + g.b * std::abs(m[k][1]) +
                                g.c * std::abs(m[k][2]) + 0.5 * skin;
      }
    }
  }
  auto boxes_overlap = [&](std::uint32_t i, std::uint32_t j, const Vec<D>& d) {
    if constexpr (D == 3) {
      for (int k = 0; k < 3; ++k)
        if (std::abs(d[k]) > build_extent_[i][k] + build_extent_[j][k]) return false;
      return !superquadric_boxes_apart(
          PlacedGrain{&build_shape_[i], p_.x[i], quaternion_of(p_.q[i])},
          PlacedGrain{&build_shape_[j], p_.x[i] - d, quaternion_of(p_.q[j])}, skin);
    } else {
      (void)i, (void)j, (void)d;
      return true;
    }
  };
  auto partners = [&](std::uint32_t i, auto&& f) GRANFLOW_DEM_INLINE_LAMBDA {
    if (i >= no) return;
    const Vec<D> xi = p_.x[i];
    const double ri = p_.r[i];
    grid_.for_each_near(xi, [&](std::uint32_t j) {
      if (half ? j <= i : j == i) return;
      const double cut = pair_reach(ri, p_.r[j], reach) + skin;
      const Vec<D> d = separation(xi, p_.x[j]);
      if (norm2(d) < cut * cut && (!boxes || boxes_overlap(i, j, d))) f(j);
    });
  };
  list_.build(n, p_.id, prev_index_, half, threads(), kChunkRows, partners);
  x_build_.assign(p_.x.begin(), p_.x.end());
  if (boxes) q_build_.assign(p_.q.begin(), p_.q.end());
  list_valid_ = true;
  chunks_.invalidate();
  ++builds_;
  update_wall_mask();
  update_species();
}

template <int D>
std::vector<std::uint32_t> DemSystem<D>::owned_pair_counts() const {
  const std::size_t no = owned();
  std::vector<std::uint32_t> count(no, 0);
  if (!list_.covers(p_.size())) return count;
  // Each entry counts for its row and, if the partner is owned too, for the partner.
  for (std::size_t i = 0; i < no; ++i)
    for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
      ++count[i];
      if (list_.nbr[k] < no) ++count[list_.nbr[k]];
    }
  return count;
}

template <int D>
PairHistories<D> DemSystem<D>::owned_pair_histories() const {
  const std::size_t no = owned();
  PairHistories<D> h;
  h.offsets.assign(no + 1, 0);
  if (!list_.covers(p_.size())) return h;
  const bool warm = shaped();
  // Only the pairs with a history to carry: a list build gives the others zero history (and
  // warm start) anyway, and most list pairs are not in contact.
  auto carried = [&](std::uint32_t k) {
    const ContactHistory<D>& c = list_.hist[k];
    bool blank = c.xi == Vec<D>{} && c.mk == Rot<D>{};
    if (warm) blank = blank && list_.warm[k] == WarmStart{};
    return !blank;
  };
  // Each entry belongs to its row and, if the partner is owned too, to the partner (seen from
  // there: negated, as ContactList::build carries a half list's pairs).
  std::vector<std::uint32_t> count(no, 0);
  for (std::size_t i = 0; i < no; ++i)
    for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
      if (!carried(k)) continue;
      ++count[i];
      if (list_.nbr[k] < no) ++count[list_.nbr[k]];
    }
  for (std::size_t i = 0; i < no; ++i) h.offsets[i + 1] = h.offsets[i] + count[i];
  std::vector<std::uint32_t> at(h.offsets.begin(), h.offsets.end() - 1);
  h.partner.resize(h.offsets[no]);
  h.hist.resize(h.offsets[no]);
  if (warm) h.warm.resize(h.offsets[no]);
  for (std::size_t i = 0; i < no; ++i)
    for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
      if (!carried(k)) continue;
      const std::uint32_t j = list_.nbr[k];
      std::uint32_t q = at[i]++;
      h.partner[q] = p_.id[j];
      h.hist[q] = list_.hist[k];
      if (warm) h.warm[q] = list_.warm[k];
      if (j < no) {
        q = at[j]++;
        h.partner[q] = p_.id[i];
        h.hist[q].xi = -list_.hist[k].xi;
        h.hist[q].mk = -list_.hist[k].mk;
        if (warm) h.warm[q] = warm_start_from_partner<D>(list_.warm[k]);
      }
    }
  return h;
}

template <int D>
void DemSystem<D>::adopt_owned(Particles<D>&& p, std::vector<ContactHistory<D>>&& wall_hist,
                               PairHistories<D>&& pairs) {
  const std::size_t n = p.size();
  p_ = std::move(p);
  ghosts_ = 0;
  wall_hist_ = std::move(wall_hist);
  // The pairs become the previous list, with one empty row more: the ghosts' (adopt_ghosts).
  pairs.offsets.push_back(pairs.offsets.back());
  list_.adopt_previous(std::move(pairs.offsets), std::move(pairs.partner), std::move(pairs.hist),
                       std::move(pairs.warm));
  if (s_.periodic.any()) {
    check_periodic_lengths();
    for (auto& x : p_.x) s_.periodic.wrap(x);
  }
  turns_valid_ = false;
  const bool do_reorder =
      force_reorder_ || (s_.reorder_interval > 0 && builds_ % s_.reorder_interval == 0);
  force_reorder_ = false;
  if (do_reorder && n > 0) {
    reorder();
    // Not kept for the next reorder, as a plain run keeps it: on ranks the copy of the wall
    // histories would add a third of the particles' memory to every rank's peak.
    scratch_h_ = {};
  } else {
    prev_index_.resize(n);
    std::iota(prev_index_.begin(), prev_index_.end(), 0u);
  }
}

template <int D>
void DemSystem<D>::adopt_ghosts(const Particles<D>& g) {
  const std::size_t no = p_.size();
  std::size_t field = 0;
  std::vector<const void*> from;
  g.for_each_field([&](const auto& a) { from.push_back(&a); });
  p_.for_each_field([&](auto& a) {
    const auto& src = *static_cast<const std::remove_reference_t<decltype(a)>*>(from[field++]);
    a.reserve(no + src.size());
    a.insert(a.end(), src.begin(), src.end());
  });
  ghosts_ = g.size();
  wall_hist_.reserve(p_.size() * walls_.count());
  wall_hist_.resize(p_.size() * walls_.count(), ContactHistory<D>{});
  prev_index_.resize(p_.size(), static_cast<std::uint32_t>(no));  // the empty row
  turns_valid_ = false;
  build_list();
}

template <int D>
void DemSystem<D>::update_wall_mask() {
  // Between two list builds no particle moves more than skin/2 from its build position (the
  // displacement check), so a static wall farther than R_i + skin from it there cannot touch
  // it before the next build: its query would fail and zero the history, which is done here.
  // The margin of skin/2 beyond what is needed covers round-off in the distance. Walls that
  // move (move_plane) or whose distance changes at a periodic wrap are always asked.
  const std::size_t n = p_.size();
  const int nw = walls_.count();
  const auto& planes = walls_.planes();
  if (nw > 32 || x_build_.size() != n) {
    wall_mask_.assign(n, ~std::uint32_t{0});
    always_walls_ = ~std::uint32_t{0};
    return;
  }
  wall_mask_.resize(n);
  always_walls_ = moved_walls_;
  for (int w = 0; w < nw; ++w) {
    bool crosses = false;
    for (int k = 0; k < D; ++k)
      if (s_.periodic.periodic[k])
        crosses =
            crosses || (w < static_cast<int>(planes.size()) ? planes[w].normal[k] != 0.0 : k < 2);
    if (crosses) always_walls_ |= std::uint32_t{1} << w;
  }
  const double skin = s_.skin;
  const auto ni = static_cast<std::int64_t>(n);
#pragma omp parallel for num_threads(threads()) schedule(static)
  for (std::int64_t i = 0; i < ni; ++i) {
    const Vec<D>& xb = x_build_[i];
    const double reach = reach_of(p_.r[i]) + skin;
    std::uint32_t m = 0;
    for (int w = 0; w < nw; ++w) {
      bool near = true;
      if (w < static_cast<int>(planes.size())) {
        near = std::abs(dot(xb - planes[w].point, planes[w].normal)) < reach;
      } else {
        const double lim = walls_.drum().radius - reach;
        near = !(lim > 0.0 && xb[0] * xb[0] + xb[1] * xb[1] < lim * lim);
      }
      if (near)
        m |= std::uint32_t{1} << w;
      else if (!((always_walls_ >> w) & 1u))
        wall_hist_[i * nw + w] = ContactHistory<D>{};
    }
    wall_mask_[i] = m;
  }
}

template <int D>
void DemSystem<D>::count_solve(const ShapeContact<D>& c, bool drum) const {
  if constexpr (D == 2) {
    if (!drum && c.rejected) return;  // rejected by the bounding circles or boxes
  } else {
    if (!drum && c.scale_k == 0.0 && !c.fallback) return;  // rejected by the bounding spheres/boxes
  }
  ShapeSolveStats& s = shape_counts_[omp_get_thread_num()].s;
  ++s.solves;
  s.iterations += c.iterations;
  s.fallbacks += c.fallback ? 1 : 0;
  s.unresolved += c.resolved ? 0 : 1;
}

template <int D>
ShapeSolveStats DemSystem<D>::shape_solve_stats() const {
  ShapeSolveStats t;
  for (const auto& c : shape_counts_) {
    t.solves += c.s.solves;
    t.iterations += c.s.iterations;
    t.fallbacks += c.s.fallbacks;
    t.unresolved += c.s.unresolved;
  }
  return t;
}

template <int D>
ShapeContact<D> DemSystem<D>::shaped_pair_geometry(std::size_t i, std::size_t j, const Vec<D>& d,
                                                   WarmStart* warm) const {
  // Solved from the grain of lower id, placed as that grain's row would place the pair
  // (−d is that row's d, bit for bit): the same bits whichever grain's row asks, so the two
  // copies of a pair across a domain face (parallel/dem_domain.hpp) stay exact opposites, and
  // the force on j is exactly minus the force on i. The warm start is seen from the solving
  // grain (its λ code negated when that is j).
  const bool lower = p_.id[i] < p_.id[j];
  const std::size_t a = lower ? i : j, b = lower ? j : i;
  const Vec<D> xb = lower ? p_.x[i] - d : p_.x[j] + d;
  if (warm != nullptr && !lower) *warm = warm_start_from_partner<D>(*warm);
  ShapeContact<D> c;
  if constexpr (D == 2) {
    const Superellipse sa = s_.section.scaled(p_.r[a]), sb = s_.section.scaled(p_.r[b]);
    c = section_pair_contact(PlacedSection{&sa, p_.x[a], turns_[a]},
                             PlacedSection{&sb, xb, turns_[b]}, warm);
  } else {
    const Superquadric sa = grain_shape(p_.r[a]), sb = grain_shape(p_.r[b]);
    c = superquadric_pair_contact(PlacedGrain{&sa, p_.x[a], quaternion_of(p_.q[a])},
                                  PlacedGrain{&sb, xb, quaternion_of(p_.q[b])}, warm);
  }
  if (!lower) {
    if (warm != nullptr) *warm = warm_start_from_partner<D>(*warm);
    c.normal = -c.normal;
    std::swap(c.arm_i, c.arm_j);
  }
  return c;
}

template <int D>
ShapeContact<D> DemSystem<D>::shaped_wall_geometry(std::size_t i, int w,
                                                   const WallContact<D>& c) const {
  const bool plane = w < static_cast<int>(walls_.planes().size());
  if constexpr (D == 2) {
    const Superellipse si = s_.section.scaled(p_.r[i]);
    const PlacedSection g{&si, p_.x[i], turns_[i]};
    if (plane) return section_plane_contact(g, p_.x[i] - c.distance * c.normal, c.normal);
    return section_circle_contact(g, walls_.drum().radius);
  } else {
    // Planes exactly, by the support function; the drum by the farthest point from its axis.
    const Superquadric si = grain_shape(p_.r[i]);
    const PlacedGrain g{&si, p_.x[i], quaternion_of(p_.q[i])};
    if (!plane) return superquadric_cylinder_contact(g, walls_.drum().radius);
    return superquadric_plane_contact(g, p_.x[i] - c.distance * c.normal, c.normal);
  }
}

template <int D>
double DemSystem<D>::grain_volume(std::size_t i) const {
  const double r = p_.r[i];
  if constexpr (D == 2) {
    return shaped() ? s_.section.scaled(r).area() : M_PI * r * r;
  } else {
    return shaped() ? grain_shape(r).volume() : 4.0 / 3.0 * M_PI * r * r * r;
  }
}

template <int D>
template <class Law, bool Periodic, bool Species, bool Shaped>
GRANFLOW_DEM_INLINE bool DemSystem<D>::pair_force(std::size_t i, std::size_t j,
                                                  ContactHistory<D>& h, WarmStart* warm, Vec<D>& f,
                                                  Rot<D>& ti, Rot<D>& tj) const {
  // PHYSICS.md §1 Contact geometry: n from j to i, overlap δ = R_i + R_j − |x_i − x_j|
  // (the minimum image of x_i − x_j on periodic axes).
  Vec<D> d = p_.x[i] - p_.x[j];
  if constexpr (Periodic) s_.periodic.minimum_image(d);
  if constexpr (Shaped) {
    // Shaped grains (docs/dem.md "Shaped grains"): the contact solve gives n, δ and the arms;
    // R* from each grain's contact radius (the equivalent radius, or 1/κ at its contact point).
    const ShapeContact<D> g = shaped_pair_geometry(i, j, d, warm);
    count_solve(g);
    if (!g.touching) {
      h = ContactHistory<D>{};
      return false;
    }
    double r_eff, m_eff, i_r;
    dem::pair_constants(contact_radius(i, g.arm_i), contact_radius(j, g.arm_j), p_.m[i], p_.m[j],
                        p_.inv_roll[i], p_.inv_roll[j], r_eff, m_eff, i_r);
    const PairForceOf<double, D> c = touching_shaped_pair<Law, D>(
        pair_[p_.mat[i] * materials_.size() + p_.mat[j]], g.normal, g.overlap, g.arm_i, g.arm_j,
        BodyOf<double, D>{p_.v[i], p_.w[i], p_.r[i]}, BodyOf<double, D>{p_.v[j], p_.w[j], p_.r[j]},
        r_eff, m_eff, i_r, s_.time_step, h);
    f = c.f;
    ti = c.ti;
    tj = c.tj;
    return true;
  }
  const double r2 = norm2(d);
  // The pair's constants: from the species table (the same expressions of the same values,
  // evaluated once per species pair: bit-identical), or per contact.
  const SpeciesPair* sp = nullptr;
  double rs;
  if constexpr (Species) {
    sp = &species_.pair(species_.row_of(i), j);
    rs = sp->rs;
  } else {
    rs = p_.r[i] + p_.r[j];
  }
  if (r2 >= rs * rs) {
    h = ContactHistory<D>{};  // contact open: history zeroed
    return false;
  }
  double r_eff, m_eff, i_r;
  std::size_t pair_index;
  if constexpr (Species) {
    r_eff = sp->r_eff;
    m_eff = sp->m_eff;
    i_r = sp->i_r;
    pair_index = sp->pair_index;
  } else {
    pair_constants(i, j, r_eff, m_eff, i_r);
    pair_index = p_.mat[i] * materials_.size() + p_.mat[j];
  }
  const PairForceOf<double, D> c = touching_pair<Law, D>(
      pair_[pair_index], d, r2, rs, BodyOf<double, D>{p_.v[i], p_.w[i], p_.r[i]},
      BodyOf<double, D>{p_.v[j], p_.w[j], p_.r[j]}, r_eff, m_eff, i_r, s_.time_step, h);
  f = c.f;
  ti = c.ti;
  tj = c.tj;
  return true;
}

template <int D>
template <class F>
GRANFLOW_DEM_INLINE void DemSystem<D>::for_each_touching_wall(std::size_t i, F&& f) {
  const int nw = walls_.count();
  auto one = [&](int w) GRANFLOW_DEM_INLINE_LAMBDA {
    ContactHistory<D>& h = wall_hist_[i * nw + w];
    WallContact<D> c;
    if (!walls_.query(w, p_.x[i], reach_of(p_.r[i]), time_, c)) {
      h = ContactHistory<D>{};
      return;
    }
    f(w, c, h);
  };
  if (nw > 32) {
    for (int w = 0; w < nw; ++w) one(w);
    return;
  }
  // Only the walls near the particle at the last list build (update_wall_mask), in order.
  const std::uint32_t all = nw == 32 ? ~std::uint32_t{0} : (std::uint32_t{1} << nw) - 1;
  for (std::uint32_t todo = (wall_mask_[i] | always_walls_) & all; todo != 0; todo &= todo - 1)
    one(__builtin_ctz(todo));
}

template <int D>
template <class Law, bool Shaped>
GRANFLOW_DEM_INLINE void DemSystem<D>::wall_forces(std::size_t i, Vec<D>& f, Rot<D>& t) {
  if constexpr (Shaped) {
    for_each_touching_wall(i, [&](int w, const WallContact<D>& c, ContactHistory<D>& h) {
      const bool drum = w >= static_cast<int>(walls_.planes().size());
      const ShapeContact<D> g = shaped_wall_geometry(i, w, c);
      if (drum) count_solve(g, true);
      if (!g.touching) {
        h = ContactHistory<D>{};
        return;
      }
      // The wall's velocity at the contact: the plane's own, or the drum's Ω ẑ × r at its own
      // surface below the grain's contact point (P + δ n, on the cylinder), where the sphere
      // kernel takes it (WallSet::query).
      Vec<D> wall_v = c.velocity;
      if (drum) wall_v = cross(c.omega, p_.x[i] + g.arm_i + g.overlap * g.normal);
      const PairForceOf<double, D> cf = touching_shaped_wall<Law, D>(
          wall_[p_.mat[i]], g.normal, g.overlap, g.arm_i, wall_v, c.omega,
          BodyOf<double, D>{p_.v[i], p_.w[i], p_.r[i]}, contact_radius(i, g.arm_i), p_.m[i],
          1.0 / p_.inv_roll[i], s_.time_step, h);
      f += cf.f;
      t += cf.ti;
    });
    return;
  }
  for_each_touching_wall(i, [&](int, const WallContact<D>& c, ContactHistory<D>& h) {
    const PairForceOf<double, D> cf =
        touching_wall<Law, D>(wall_[p_.mat[i]], c.normal, c.distance, c.velocity, c.omega,
                              BodyOf<double, D>{p_.v[i], p_.w[i], p_.r[i]}, p_.m[i],
                              1.0 / p_.inv_roll[i], s_.time_step, h);
    f += cf.f;
    t += cf.ti;
  });
}

template <int D>
template <class Law, bool Periodic, bool Species, bool Shaped, bool Halo>
void DemSystem<D>::scalar_rows(std::int64_t lo, std::int64_t hi, const ForceSink& sink) {
  for (std::int64_t i = lo; i < hi; ++i) {
    Vec<D> fi{};
    Rot<D> ti{};
    for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
      const std::uint32_t j = list_.nbr[k];
      Vec<D> f;
      Rot<D> a, b;
      WarmStart* warm = Shaped ? &list_.warm[k] : nullptr;
      if (pair_force<Law, Periodic, Species, Shaped>(i, j, list_.hist[k], warm, f, a, b)) {
        fi += f;
        ti += a;
        sink.template partner<Halo>(j, f, b);
      }
    }
    wall_forces<Law, Shaped>(i, fi, ti);
    sink.f[i] += fi;
    sink.t[i] += ti;
  }
}

/// Whether any bit of the history is set (−0.0 included, so that skipping the zeroing of
/// an all-zero history changes nothing).
template <int D>
GRANFLOW_DEM_INLINE bool has_bits(const ContactHistory<D>& h) {
  std::uint64_t any = 0;
  for (int k = 0; k < D; ++k) any |= std::bit_cast<std::uint64_t>(h.xi[k]);
  if constexpr (D == 2)
    any |= std::bit_cast<std::uint64_t>(h.mk);
  else
    for (int k = 0; k < 3; ++k) any |= std::bit_cast<std::uint64_t>(h.mk[k]);
  return any != 0;
}

template <int D>
int DemSystem<D>::lane_width() const {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  static const bool avx512 =
      __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  const bool fits = !shaped() && normal_law_has_lanes(s_.normal) && !s_.periodic.any() &&
                    s_.list == ListMode::Half && species_.active(p_.size()) && walls_.count() <= 32;
  if (!fits || !GRANFLOW_HAS_LANES) return 0;
  if (s_.lane_width >= 8 && avx512) return 8;
  if (s_.lane_width >= 4 && avx2) return 4;
  return 0;
}

// The lane loops (lane_rows.inc), four contacts at a time with AVX2 and eight with AVX-512.
#if GRANFLOW_HAS_LANES
#define GRANFLOW_LANE_ROWS lane_rows_avx2
#define GRANFLOW_LANE_NAMESPACE lanes4
#define GRANFLOW_LANE_TARGET "avx2"
#include "granflow/dem/lane_rows.inc"
#undef GRANFLOW_LANE_ROWS
#undef GRANFLOW_LANE_NAMESPACE
#undef GRANFLOW_LANE_TARGET
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 64-byte vectors only inside avx512f functions
#define GRANFLOW_LANE_ROWS lane_rows_avx512
#define GRANFLOW_LANE_NAMESPACE lanes8
#define GRANFLOW_LANE_TARGET "avx512f,avx512dq"
#include "granflow/dem/lane_rows.inc"
#undef GRANFLOW_LANE_ROWS
#undef GRANFLOW_LANE_NAMESPACE
#undef GRANFLOW_LANE_TARGET
#pragma GCC diagnostic pop
#endif

template <int D>
bool DemSystem<D>::compute_forces(bool kick) {
  const bool periodic = s_.periodic.any();
  const bool species = species_.active(p_.size());
  // The force loop instantiated for this run: normal law, periodic axes, species table, or
  // shaped grains (half list, no species table).
  if (shaped() && shape_counts_.size() < static_cast<std::size_t>(threads()))
    shape_counts_.resize(threads());
  refresh_turns();
  const auto with_law = [&]<class Law>() {
    if (shaped())
      return periodic ? compute_forces_with<Law, true, false, true>(kick)
                      : compute_forces_with<Law, false, false, true>(kick);
    if (periodic)
      return species ? compute_forces_with<Law, true, true, false>(kick)
                     : compute_forces_with<Law, true, false, false>(kick);
    return species ? compute_forces_with<Law, false, true, false>(kick)
                   : compute_forces_with<Law, false, false, false>(kick);
  };
  const auto start = std::chrono::steady_clock::now();
  const bool kicked = with_normal_law(s_.normal, with_law);
  force_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  forces_valid_ = true;
  return kicked;
}

template <int D>
template <class Law, bool Periodic, bool Species, bool Shaped>
bool DemSystem<D>::compute_forces_with(bool kick) {
  const std::size_t n = p_.size();
  const auto ni = static_cast<std::int64_t>(n);
  const int nt = threads();
  if (s_.list == ListMode::Full) {
#pragma omp parallel for num_threads(nt) schedule(static)
    for (std::int64_t i = 0; i < ni; ++i) {
      Vec<D> fi{};
      Rot<D> ti{};
      for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
        Vec<D> f;
        Rot<D> a, b;
        WarmStart* warm = Shaped ? &list_.warm[k] : nullptr;
        if (pair_force<Law, Periodic, Species, Shaped>(i, list_.nbr[k], list_.hist[k], warm, f, a,
                                                       b)) {
          fi += f;
          ti += a;
        }
      }
      wall_forces<Law, Shaped>(i, fi, ti);
      p_.f[i] = fi;
      p_.t[i] = ti;
    }
    return false;  // other rows still read v_i and ω_i: kick afterwards
  }
  constexpr bool kLaneLaw = Law::kLanes && !Periodic && Species && !Shaped;
  const int width = kLaneLaw ? lane_width() : 0;
  if (width > 0) lane_scratch_.resize(nt);
  // Rows [lo, hi) of the half list, their forces added to `sink`.
  auto rows = [&]<bool Halo>(std::int64_t lo, std::int64_t hi, const ForceSink& sink) {
    if constexpr (kLaneLaw) {
#if GRANFLOW_HAS_LANES
      if (width == 8) return lane_rows_avx512<Law, Halo>(lo, hi, sink);
      if (width == 4) return lane_rows_avx2<Law, Halo>(lo, hi, sink);
#endif
    }
    scalar_rows<Law, Periodic, Species, Shaped, Halo>(lo, hi, sink);
  };
  if (nt == 1) {
    std::fill(p_.f.begin(), p_.f.end(), Vec<D>{});
    std::fill(p_.t.begin(), p_.t.end(), Rot<D>{});
    rows.template operator()<false>(0, ni,
                                    ForceSink{p_.f.data(), p_.t.data(), ni, nullptr, nullptr});
    return false;  // p_.f[j] of a later row j may still change: kick afterwards
  }
  // Several threads: chunks of rows, each writing its own rows' forces and its reactions on
  // later rows to its halo; then each row adds the halos that reach it, in chunk order, so the
  // sums do not depend on the threads (core/halo_chunks.hpp). A thread kicks the rows of the
  // chunks it computed as soon as their forces are complete.
  if (!chunks_.valid()) update_chunks();
  chunks_.run(
      nt,
      [&](int c) {
        const std::int64_t lo = chunks_.row(c), hi = chunks_.row(c + 1);
        std::fill(p_.f.begin() + lo, p_.f.begin() + hi, Vec<D>{});
        std::fill(p_.t.begin() + lo, p_.t.begin() + hi, Rot<D>{});
        Vec<D>* hf = halo_f_.data() + chunks_.halo_at(c);
        Rot<D>* ht = halo_t_.data() + chunks_.halo_at(c);
        std::fill(hf, halo_f_.data() + chunks_.halo_at(c + 1), Vec<D>{});
        std::fill(ht, halo_t_.data() + chunks_.halo_at(c + 1), Rot<D>{});
        rows.template operator()<true>(lo, hi, ForceSink{p_.f.data(), p_.t.data(), hi, hf, ht});
      },
      [&](std::int64_t i, std::int64_t h) {
        p_.f[i] += halo_f_[h];
        p_.t[i] += halo_t_[h];
      },
      [&](int c) {
        if (kick)
          for (std::int64_t i = chunks_.row(c); i < chunks_.row(c + 1); ++i) half_kick(i);
      });
  return kick;
}

template <int D>
void DemSystem<D>::update_chunks() {
  chunks_.layout(static_cast<std::int64_t>(p_.size()), kChunkRows, list_.offsets.data(),
                 list_.nbr.data(), threads());
  halo_f_.resize(chunks_.halo_size());
  halo_t_.resize(chunks_.halo_size());
}

template <int D>
void DemSystem<D>::replace_walls(const WallSet<D>& w, const std::vector<int>& from) {
  const int no = walls_.count(), nn = w.count();
  std::vector<ContactHistory<D>> h(p_.size() * nn);
  for (std::size_t i = 0; i < p_.size(); ++i)
    for (int k = 0; k < nn; ++k)
      if (from[k] >= 0 && from[k] < no) h[i * nn + k] = wall_hist_[i * no + from[k]];
  walls_ = w;
  wall_hist_.swap(h);
  moved_walls_ = 0;
  update_wall_mask();
  forces_valid_ = false;
}

template <int D>
double DemSystem<D>::wall_normal_force(int w) const {
  refresh_turns();
  double total = 0.0;
  for (std::size_t i = 0; i < owned(); ++i) {
    WallContact<D> c;
    if (!walls_.query(w, p_.x[i], reach_of(p_.r[i]), time_, c)) continue;
    double vn = dot(p_.v[i] - c.velocity, c.normal);  // ω × n has no normal part
    const PairParams& pp = wall_[p_.mat[i]];
    double delta = p_.r[i] - c.distance, r_eff = p_.r[i];
    if (shaped()) {  // the contact point's own normal velocity, δ and R* (shaped grains)
      const ShapeContact<D> g = shaped_wall_geometry(i, w, c);
      if (!g.touching) continue;
      delta = g.overlap;
      vn = dot(p_.v[i] + cross(p_.w[i], g.arm_i) - c.velocity, g.normal);
      r_eff = contact_radius(i, g.arm_i);
    }
    total += with_normal_law(s_.normal, [&]<class Law>() {
      return Law::eval(normal_params<Law>(pp), delta, vn, r_eff, p_.m[i]).fn;
    });
  }
  return total;
}

template <int D>
void DemSystem<D>::check_periodic_lengths() const {
  double rmax = 0.0;
  for (double r : p_.r) rmax = std::max(rmax, r);
  for (int k = 0; k < D; ++k) {
    if (!s_.periodic.periodic[k]) continue;
    const double need = 2.0 * (pair_reach(rmax, rmax, reach_factor()) + s_.skin);
    if (!(s_.periodic.length(k) >= need))
      throw RunError(fmt::format(
          "DEM periodic axis {}: length {:.6g} m is shorter than 2 × (largest diameter {:.6g} m + "
          "skin {:.6g} m) = {:.6g} m",
          k, s_.periodic.length(k), 2.0 * rmax, s_.skin, need));
  }
}

template <int D>
ContactHistory<D> DemSystem<D>::pair_history(std::uint32_t a, std::uint32_t b) const {
  if (!list_.covers(p_.size())) return {};
  return list_.history(index_of(a), a, index_of(b), b);
}

template <int D>
ContactStats DemSystem<D>::contact_stats() const {
  if (!list_.covers(p_.size())) return {};
  refresh_turns();
  // Rows [lo, hi): their touching pairs (counted once in a half list, twice in a full one),
  // wall contacts, and the first contact of largest overlap in row order.
  const std::size_t no = owned();
  auto scan = [&](std::size_t lo, std::size_t hi, ContactStats& s, std::size_t& pairs) {
    for (std::size_t i = lo; i < hi; ++i) {
      for (std::uint32_t k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k) {
        const std::uint32_t j = list_.nbr[k];
        double delta;
        if (shaped()) {
          // Warm-started from a copy of the pair's last solve: as the force pass solves it.
          WarmStart warm = list_.warm[k];
          const ShapeContact<D> g = shaped_pair_geometry(i, j, separation(p_.x[i], p_.x[j]), &warm);
          delta = g.touching ? g.overlap : 0.0;
        } else {
          delta = p_.r[i] + p_.r[j] - norm(separation(p_.x[i], p_.x[j]));
        }
        if (delta > 0.0) {
          // A pair with a ghost is counted on both ranks: here only if this id is the lower.
          if (j < no || p_.id[i] < p_.id[j]) ++pairs;
          const double ratio = delta / (2.0 * std::min(p_.r[i], p_.r[j]));
          if (ratio > s.max_overlap_ratio) {
            s.max_overlap_ratio = ratio;
            s.worst_id = p_.id[i];
            s.worst_partner = static_cast<int>(p_.id[j]);
          }
        }
      }
      for (int w = 0; w < walls_.count(); ++w) {
        WallContact<D> c;
        if (walls_.query(w, p_.x[i], reach_of(p_.r[i]), time_, c)) {
          double delta = p_.r[i] - c.distance;
          if (shaped()) {
            const ShapeContact<D> g = shaped_wall_geometry(i, w, c);
            if (!g.touching) continue;
            delta = g.overlap;
          }
          ++s.contacts;
          const double ratio = delta / (2 * p_.r[i]);
          if (ratio > s.max_overlap_ratio) {
            s.max_overlap_ratio = ratio;
            s.worst_id = p_.id[i];
            s.worst_partner = -(w + 2);
          }
        }
      }
    }
  };
  // Contiguous shares, joined in row order: the same result as one pass on any thread count.
  const int nt = threads();
  std::vector<ContactStats> part(nt);
  std::vector<std::size_t> pairs(nt, 0);
  const std::size_t n = no;
#pragma omp parallel num_threads(nt)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    scan(n * t / nt, n * (t + 1) / nt, part[t], pairs[t]);
  }
  ContactStats s = part[0];
  std::size_t all_pairs = pairs[0];
  for (int t = 1; t < nt; ++t) {
    s.contacts += part[t].contacts;
    all_pairs += pairs[t];
    if (part[t].max_overlap_ratio > s.max_overlap_ratio) {
      s.max_overlap_ratio = part[t].max_overlap_ratio;
      s.worst_id = part[t].worst_id;
      s.worst_partner = part[t].worst_partner;
    }
  }
  s.pair_contacts = s_.list == ListMode::Full ? all_pairs / 2 : all_pairs;
  s.contacts += s.pair_contacts;
  return s;
}

template <int D>
double DemSystem<D>::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < owned(); ++i) e += 0.5 * p_.m[i] * norm2(p_.v[i]);
  return e;
}

template <int D>
double DemSystem<D>::rotational_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < owned(); ++i) {
    if constexpr (D == 2) {
      e += 0.5 * p_.w[i] * p_.w[i] / p_.inv_i[i];
    } else if (shaped()) {  // Σ_k I_k ω_k²/2 in the body frame
      const Vec3 wb = quaternion_of(p_.q[i]).rotate_inverse(p_.w[i]);
      const Vec3& inv = p_.inv_ip[i];
      e += 0.5 * (wb[0] * wb[0] / inv[0] + wb[1] * wb[1] / inv[1] + wb[2] * wb[2] / inv[2]);
    } else {
      e += 0.5 * norm2(p_.w[i]) / p_.inv_i[i];
    }
  }
  return e;
}

template <int D>
double DemSystem<D>::potential_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < owned(); ++i) e -= p_.m[i] * dot(s_.gravity, p_.x[i]);
  return e;
}

template <int D>
std::size_t DemSystem<D>::memory_bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t s = 0;
  p_.for_each_field([&](const auto& a) { s += b(a); });
  s += list_.memory_bytes() + b(prev_index_) + b(perm_) + b(x_build_) + b(wall_hist_) + b(halo_f_) +
       b(halo_t_) + b(scratch_) + b(scratch_h_) + b(wall_mask_) + species_.memory_bytes();
  return s;
}

template <int D>
void DemSystem<D>::save_state(BinaryWriter& out) const {
  write_state(out, list_valid_, forces_valid_, p_, list_, x_build_, q_build_, wall_hist_);
}

template <int D>
void DemSystem<D>::write_state_head(BinaryWriter& out, bool list_valid, bool forces_valid) const {
  out.tag("dem_system");
  out.put<std::int32_t>(D);
  out.put(time_);
  out.put(step_);
  out.put(builds_);
  out.put(next_id_);
  out.put<std::uint8_t>(list_valid);
  out.put<std::uint8_t>(forces_valid);
}

template <int D>
void DemSystem<D>::write_state_tail(BinaryWriter& out) const {
  if (!s_.periodic.any()) return;  // absent without periodic axes: the format stays as it was
  out.tag("dem_periodic");
  for (int k = 0; k < D; ++k) {
    out.put<std::uint8_t>(s_.periodic.periodic[k]);
    out.put(s_.periodic.lo[k]);
    out.put(s_.periodic.hi[k]);
  }
}

template <int D>
void DemSystem<D>::write_state(BinaryWriter& out, bool list_valid, bool forces_valid,
                               const Particles<D>& p, const ContactList<D>& list,
                               const std::vector<Vec<D>>& x_build,
                               const std::vector<Orientation<D>>& q_build,
                               const std::vector<ContactHistory<D>>& wall_hist) const {
  // The layout a distributed run writes too (DistributedDemSimulation::save_state).
  write_state_head(out, list_valid, forces_valid);
  p.for_each_field([&](const auto& a) { out.put(a); });
  out.tag("dem_lists");
  list.save(out);
  out.put(x_build);
  out.put(wall_hist);
  if (D == 3 && shaped()) out.put(q_build);  // absent otherwise: their format stays as it was
  write_state_tail(out);
}

template <int D>
bool DemSystem<D>::load_clock_state(BinaryReader& in) {
  in.expect_tag("dem_system");
  if (in.get<std::int32_t>() != D) throw RunError("checkpoint has another dimension");
  in.get(time_);
  in.get(step_);
  in.get(builds_);
  in.get(next_id_);
  const bool list_valid = in.get<std::uint8_t>() != 0;
  forces_valid_ = in.get<std::uint8_t>() != 0;
  return list_valid;
}

template <int D>
void DemSystem<D>::check_periodic_state(BinaryReader& in) const {
  if (!s_.periodic.any()) return;
  in.expect_tag("dem_periodic");
  for (int k = 0; k < D; ++k) {
    const bool per = in.get<std::uint8_t>() != 0;
    const double lo = in.get<double>(), hi = in.get<double>();
    if (per != s_.periodic.periodic[k] ||
        (per && (lo != s_.periodic.lo[k] || hi != s_.periodic.hi[k])))
      throw RunError("checkpoint has other periodic boundaries than the case");
  }
}

template <int D>
void DemSystem<D>::load_state(BinaryReader& in) {
  list_valid_ = load_clock_state(in);
  p_.for_each_field([&](auto& a) { in.get(a); });
  ghosts_ = 0;
  turns_valid_ = false;
  in.expect_tag("dem_lists");
  list_.load(in);
  in.get(x_build_);
  in.get(wall_hist_);
  if (D == 3 && shaped()) in.get(q_build_);
  for (auto m : p_.mat)
    if (m >= materials_.size()) throw RunError("checkpoint names an unknown DEM material");
  if (wall_hist_.size() != p_.size() * walls_.count())
    throw RunError("checkpoint does not match the case's walls");
  update_wall_mask();  // a function of the build positions: the same as before the save
  update_species();
  chunks_.invalidate();  // remade from the list, as before the save
  check_periodic_state(in);
}

template class DemSystem<2>;
template class DemSystem<3>;

}  // namespace granflow::dem

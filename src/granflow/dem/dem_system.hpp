#pragma once
// The DEM engine for D = 2 (disks, rods and their superellipse sections) and 3 (spheres and
// superquadrics): velocity Verlet (PHYSICS.md §1), a cell grid + Verlet list with a skin in CSR
// layout, contact history carried across list rebuilds and particle reordering by partner id,
// walls, periodic axes, OpenMP over particles.
//
// Periodic axes (DemSettings::periodic): positions are wrapped into the box at every drift,
// the cell grid wraps around, and every pair vector (list building, contact, displacement
// check) is the minimum image. A pair is still identified by the partners' ids, so its history
// survives a wrap and any rebuild. Needs a periodic length >= 2 × (largest diameter + skin).
//
// Lists: `Half` stores each pair once (row of the lower index) and writes both particles'
// forces (serial, or on several threads by chunks of rows, each with a halo for its reactions
// on later rows, added in chunk order: the same bits on any number of threads above one);
// `Full` stores each pair in
// both rows and each particle sums its own row only. The contact kernel is exactly
// antisymmetric in (i, j), so the two copies of a contact's history stay exact opposites and
// a Full-list run is bit-identical for any thread count.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "granflow/core/binary_io.hpp"
#include "granflow/core/chunk_layout.hpp"
#include "granflow/core/chunk_queue.hpp"
#include "granflow/core/error.hpp"
#include "granflow/core/halo_chunks.hpp"
#include "granflow/core/vec.hpp"
#include "granflow/dem/contact/contact.hpp"
#include "granflow/dem/contact/contact_settings.hpp"
#include "granflow/dem/contact/normal_law_table.hpp"
#include "granflow/dem/contact_list.hpp"
#include "granflow/dem/particles.hpp"
#include "granflow/dem/shape/mean_curvature.hpp"
#include "granflow/dem/shape/rigid_rotation.hpp"
#include "granflow/dem/shape/superellipse.hpp"
#include "granflow/dem/shape/superellipse_contact.hpp"
#include "granflow/dem/shape/superquadric.hpp"
#include "granflow/dem/shape/superquadric_contact.hpp"
#include "granflow/dem/species_table.hpp"
#include "granflow/dem/state_on_disk.hpp"
#include "granflow/geometry/walls.hpp"
#include "granflow/neighbor/cell_grid.hpp"
#include "granflow/neighbor/periodic_box.hpp"

namespace granflow::dem {

enum class ListMode { Half, Full };

struct Material {
  double youngs_modulus = 0.0;  // Pa (infinity: rigid, e.g. a rigid wall)
  double poisson_ratio = 0.0;
  double density = 0.0;  // kg/m^3
};

/// PHYSICS.md §1 Effective properties: E*, G* from both materials (an infinite E drops out).
PairParams make_pair_params(const Material& a, const Material& b, const ContactSettings& s);
/// PHYSICS.md §1 Effective properties: E* = 1/((1 − ν_a²)/E_a + (1 − ν_b²)/E_b).
double effective_youngs_modulus(const Material& a, const Material& b);

/// R of a shaped grain in its contact laws (DemSettings::contact_radius).
enum class ContactRadius { Equivalent, MeanCurvature };

template <int D>
struct DemSettings {
  double time_step = 1e-5;
  Vec<D> gravity{};
  double skin = 1e-4;  // Verlet skin, m
  NormalModel normal = NormalModel::Hertz;
  ListMode list = ListMode::Half;
  int threads = 0;  // 0: OpenMP default
  // Below this many particles the step runs on one thread: the work per step is too small to
  // pay for the fork/join, and on a loaded machine OpenMP's spinning barriers make 2 threads
  // several times slower than 1 (docs/dem.md "Threads"). 0: always use `threads`.
  std::size_t parallel_min_particles = 2000;
  int reorder_interval = 10;     // reorder particles by cell every this many list rebuilds
  double rod_length = 0.05;      // 2D only: disk = rod of this length
  double viscous_damping = 0.0;  // 1/s; a global drag −c v, used only while packing
  PeriodicBox<D> periodic;       // periodic axes and their [lo, hi) (none by default)
  // The widest lanes for Hertz contacts (contact/contact_lanes.hpp): 8 (AVX-512 where the CPU
  // has it, else AVX2's 4), 4, or 0 (one at a time). All give the same bits, so this only
  // exists to compare them.
  int lane_width = 8;
  // Shaped grains (docs/dem.md "Shaped grains"). 2D: every grain is `section` scaled by its
  // radius (the half-axis a), with mass ρ·area·rod_length. 3D: every grain is `grain` scaled by
  // its radius, but for its half-axis c, which is `grain_half_length` for every grain where that
  // is > 0 (rods of one length); mass ρV and the principal moments of the superquadric.
  // Off: disks and spheres.
  bool shaped = false;
  Superellipse section = Superellipse::make(1.0, 1.0, 2.0);
  Superquadric grain = Superquadric::make(1.0, 1.0, 1.0, 2.0, 2.0);
  double grain_half_length = 0.0;  // 3D: m (0: c scales with the radius as a and b do)
  // Shaped grains: each grain's R in the Hertz and rolling laws (R* = R_i R_j / (R_i + R_j), a
  // wall's R* = R_i): its area- or volume-equivalent radius, or 1/κ with κ the mean curvature of
  // its surface at its contact point, clamped to 1/10 to 10 times the equivalent radius
  // (shape/mean_curvature.hpp; docs/dem.md "The contact radius").
  ContactRadius contact_radius = ContactRadius::Equivalent;
};

/// The contact geometry of shaped grains: superellipse sections in 2D, superquadrics in 3D.
template <int D>
using ShapeContact = std::conditional_t<D == 2, SectionContact, GrainContact>;

/// How the shaped grains' contact solves went (docs/dem.md "Shaped grains").
struct ShapeSolveStats {
  std::int64_t solves = 0;      // pairs within their bounding boxes, solved by Newton
  std::int64_t iterations = 0;  // Newton iterations, in all
  std::int64_t fallbacks = 0;   // solves that fell back to the support-function search
  std::int64_t unresolved = 0;  // contacts neither solve could place (skipped)
};

struct ContactStats {
  std::size_t contacts = 0;        // particle–particle + particle–wall
  std::size_t pair_contacts = 0;   // particle–particle only
  double max_overlap_ratio = 0.0;  // max δ / (2 min(R_i, R_j))
  std::uint32_t worst_id = 0;      // a particle of the most overlapping contact
  int worst_partner = -1;          // its partner's id, or −(wall index + 2) for a wall
};

template <int D>
class DemSystem;

/// A domain decomposition's hold on a DemSystem (parallel/dem_domain.hpp), called at two points
/// of each step: after the drift, to refresh the ghosts and agree on all ranks whether a list
/// build is due; and in place of the list build, to move particles between ranks and choose
/// the ghosts. Virtual at this level only: a few calls per step.
template <int D>
class DomainLink {
 public:
  virtual ~DomainLink() = default;
  /// Refreshes the ghosts' states; returns whether any rank asks for a list build.
  virtual bool after_drift(DemSystem<D>& s, bool rebuild_here) = 0;
  /// Migrates, chooses the ghosts and builds the list (DemSystem::adopt_owned, adopt_ghosts).
  virtual void rebuild(DemSystem<D>& s) = 0;
};

/// Every pair history that each of a set of particles takes part in, seen from that particle
/// (CSR): what a particle carries to another rank, and what a gathered checkpoint's list holds.
template <int D>
struct PairHistories {
  std::vector<std::uint32_t> offsets{0};  // particle i's entries: [offsets[i], offsets[i + 1])
  std::vector<std::uint32_t> partner;     // the partner's id
  std::vector<ContactHistory<D>> hist;
  std::vector<WarmStart> warm;  // shaped grains only
};

template <int D>
class DemSystem {
 public:
  explicit DemSystem(const DemSettings<D>& s = {}) : s_(s) {
    if (shaped()) shape_counts_.resize(std::max(1, omp_get_max_threads()));
    list_.keep_warm_starts(shaped());
    if (shaped()) {
      if constexpr (D == 2) {
        eq_factor_ = s_.section.equivalent_radius();
      } else {
        // The x–y section's bounding radius and, for rods of one length, the volume of the
        // grain of radius 1 (V ∝ a b c: the grain of radius r has r² times it).
        section_rb_ = Superellipse::make(s_.grain.a, s_.grain.b, s_.grain.n2).rb;
        eq_factor_ = s_.grain.equivalent_radius();
        if (fixed_length()) eq_factor_ = grain_shape(1.0).equivalent_radius();
      }
    }
  }

  // --- set-up -------------------------------------------------------------------------------
  int add_material(const Material& m) {
    materials_.push_back(m);
    pair_.resize(materials_.size() * materials_.size());
    wall_.resize(materials_.size());
    return static_cast<int>(materials_.size()) - 1;
  }
  void set_pair_settings(int a, int b, const ContactSettings& c) {
    const auto n = materials_.size();
    pair_[a * n + b] = pair_[b * n + a] = make_pair_params(materials_[a], materials_[b], c);
  }
  void set_wall_settings(int a, const Material& wall, const ContactSettings& c) {
    wall_[a] = make_pair_params(materials_[a], wall, c);
  }
  void set_walls(const WallSet<D>& w) {
    walls_ = w;
    wall_hist_.assign(p_.size() * walls_.count(), {});
    update_wall_mask();
  }
  /// Replaces the walls with `w`, keeping contact history: new wall k takes the history of old
  /// wall from[k] (−1: none). Used to add and remove the packing lid.
  void replace_walls(const WallSet<D>& w, const std::vector<int>& from);
  /// Moves plane `w` (see WallSet::move_plane).
  void move_plane(int w, const Vec<D>& point, const Vec<D>& velocity) {
    walls_.move_plane(w, point, velocity);
    if (w < 32) {  // a wall that moves is never culled
      moved_walls_ |= std::uint32_t{1} << w;
      always_walls_ |= std::uint32_t{1} << w;
    }
  }
  /// Total normal force (N; per rod of length L in 2D) that the particles press on wall `w`
  /// with, from the normal law at the current state (no history changes).
  double wall_normal_force(int w) const;
  /// Adds a particle; returns its stable id.
  std::uint32_t add_particle(const Vec<D>& x, double radius, int material, const Vec<D>& v = {},
                             const Rot<D>& w = {}) {
    double m, inertia;
    const double rho = materials_.at(material).density;
    mass_and_inertia<D>(radius, rho, s_.rod_length, m, inertia);
    double r_roll = radius;  // the radius of the rolling inertia I + m R²
    Rot<D> inv_ip{};
    if constexpr (D == 2) {
      if (shaped()) {
        const Superellipse sec = s_.section.scaled(radius);
        section_mass_and_inertia(sec, rho, s_.rod_length, m, inertia);
        r_roll = radius * equivalent_radius_factor();
      }
      inv_ip = 1.0 / inertia;
    } else {
      if (shaped()) {
        // The superquadric's mass ρV and principal moments (superquadric.hpp); the rolling
        // inertia with the smallest of them, about which the grain turns most easily.
        const Superquadric g = grain_shape(radius);
        m = rho * g.volume();
        const Vec3 ip = g.principal_inertia(rho);
        inertia = std::min({ip[0], ip[1], ip[2]});
        inv_ip = Vec3{{1.0 / ip[0], 1.0 / ip[1], 1.0 / ip[2]}};
        r_roll = equivalent_radius(radius);
      } else {
        inv_ip = Vec3{{1.0 / inertia, 1.0 / inertia, 1.0 / inertia}};
      }
    }
    p_.for_each_field([](auto& a) { a.emplace_back(); });  // zero, then set
    const std::size_t i = p_.size() - 1;
    p_.x[i] = x;
    p_.v[i] = v;
    p_.w[i] = w;
    p_.r[i] = radius;
    p_.m[i] = m;
    p_.inv_m[i] = 1.0 / m;
    p_.inv_i[i] = 1.0 / inertia;
    p_.inv_roll[i] = 1.0 / (inertia + m * r_roll * r_roll);
    p_.inv_ip[i] = inv_ip;
    if constexpr (D == 3)
      if (shaped()) p_.q[i] = Orientation<3>{1.0, 0.0, 0.0, 0.0};  // body axes = world axes
    p_.id[i] = next_id_;
    p_.mat[i] = static_cast<std::uint8_t>(material);
    for (int k = 0; k < walls_.count(); ++k) wall_hist_.push_back({});
    invalidate();
    return next_id_++;
  }
  /// Room for n particles in all, so that adding them does not leave spare capacity (a set-up
  /// that knows its count).
  void reserve_particles(std::size_t n) {
    p_.for_each_field([&](auto& a) { a.reserve(n); });
    wall_hist_.reserve(n * walls_.count());
  }
  /// Uses up the next id without adding a particle: a set-up by bricks (parallel/dem_domain.hpp)
  /// adds only its brick's particles of a whole system, each with its id there.
  void skip_id() { ++next_id_; }
  /// Removes the particles with keep[i] == false (trimming a packing). Particle–particle
  /// history is dropped (the list is rebuilt); wall history is kept.
  void remove_if_not(const std::vector<bool>& keep);
  /// Zeroes all velocities and angular velocities.
  void stop_motion() {
    std::fill(p_.v.begin(), p_.v.end(), Vec<D>{});
    std::fill(p_.w.begin(), p_.w.end(), Rot<D>{});
  }
  DemSettings<D>& settings() { return s_; }
  const DemSettings<D>& settings() const { return s_; }
  void set_time(double t) { time_ = t; }
  /// Time and step index back to zero (after packing, the run starts at t = 0).
  void reset_clock() {
    time_ = 0.0;
    step_ = 0;
  }

  // --- running ------------------------------------------------------------------------------
  void step();

  // --- state --------------------------------------------------------------------------------
  const Particles<D>& particles() const { return p_; }
  Particles<D>& particles_mutable() {
    turns_valid_ = false;  // the caller may turn grains
    return p_;
  }
  const WallSet<D>& walls() const { return walls_; }
  double time() const { return time_; }
  std::int64_t step_index() const { return step_; }
  std::size_t size() const { return p_.size(); }
  /// The particles this system integrates: the first owned() of particles(); the others are
  /// ghosts, copies of particles other ranks own (domain decomposition), whose forces are not
  /// used. All of them without a decomposition.
  std::size_t owned() const { return p_.size() - ghosts_; }
  std::int64_t list_builds() const { return builds_; }
  /// Index of the particle with stable id `id` (linear search; tests and set-up only).
  std::size_t index_of(std::uint32_t id) const {
    return static_cast<std::size_t>(std::find(p_.id.begin(), p_.id.end(), id) - p_.id.begin());
  }
  /// History of the contact between the particles with ids a and b, as seen from a
  /// (zero if none). For tests.
  ContactHistory<D> pair_history(std::uint32_t a, std::uint32_t b) const;
  const ContactHistory<D>& wall_history(std::size_t i, int w) const {
    return wall_hist_[i * walls_.count() + w];
  }
  ContactStats contact_stats() const;
  /// Wall seconds spent in the force loops (pairs and walls) by this process so far (timing,
  /// not state: a restart starts it from zero). An MPI run compares it between the ranks.
  double force_seconds() const { return force_seconds_; }
  /// Whether the grains are shaped (DemSettings::shaped).
  bool shaped() const { return s_.shaped; }
  /// The contact solves of shaped grains so far (zero without shapes).
  ShapeSolveStats shape_solve_stats() const;
  /// Bounding radius / radius: the reach of a grain for lists and wall culling (1 for spheres).
  /// For 3D rods of one length (DemSettings::grain_half_length) the ratio of the thinnest grain
  /// held, an upper bound of every grain's (2 R_max × it bounds any pair's reach).
  double reach_factor() const {
    if (!shaped() || !fixed_length()) return reach_factor_for(1.0);  // the same for any radius
    return reach_factor_for(p_.r.empty() ? 1.0 : *std::min_element(p_.r.begin(), p_.r.end()));
  }
  /// reach_factor of a system whose thinnest grain has radius `rmin` (a whole system that
  /// this one holds a share of).
  double reach_factor_for(double rmin) const {
    if (!shaped()) return 1.0;
    if constexpr (D == 2) {
      return s_.section.rb;
    } else {
      if (!fixed_length()) return s_.grain.rb;
      return grain_shape(rmin).rb / rmin;
    }
  }
  /// The bounding radius of a grain of radius r: its reach.
  double reach_of(double r) const {
    if constexpr (D == 3)
      if (shaped() && fixed_length()) return grain_shape(r).rb;
    return r * reach_factor();
  }
  /// Area- (2D) or volume-equivalent (3D) radius / radius: R* of the Hertz and rolling laws for
  /// shaped grains (3D rods of one length: of the grain of radius 1).
  double equivalent_radius_factor() const { return eq_factor_; }
  /// The equivalent radius of a grain of radius r (R* of its contacts).
  double equivalent_radius(double r) const {
    if constexpr (D == 3)
      if (shaped() && fixed_length()) return eq_factor_ * std::cbrt(r * r);  // V ∝ r²
    return r * eq_factor_;
  }
  /// Shaped grain i's R in its contact laws at its contact point `arm` (minus its centre, world):
  /// its equivalent radius, or with ContactRadius::MeanCurvature the clamped 1/κ there.
  double contact_radius(std::size_t i, const Vec<D>& arm) const {
    const double r_eq = equivalent_radius(p_.r[i]);
    if (s_.contact_radius != ContactRadius::MeanCurvature) return r_eq;
    if constexpr (D == 2) {
      const Superellipse sec = s_.section.scaled(p_.r[i]);
      return curvature_radius(mean_curvature(sec, turns_[i].to_body(arm)), r_eq);
    } else {
      const Superquadric g = grain_shape(p_.r[i]);
      return curvature_radius(mean_curvature(g, quaternion_of(p_.q[i]).rotate_inverse(arm)), r_eq);
    }
  }
  /// 3D shaped grains: the superquadric of the grain of radius r (DemSettings::grain).
  Superquadric grain_shape(double r) const {
    if (!fixed_length()) return s_.grain.scaled(r);
    // a and b scale, c is fixed: for n1 = 2 the bounding radius is max(r2, c) with r2 the
    // section's (superquadric.hpp); otherwise the corner of the (r2, c) box bounds it (by sqrt,
    // not std::hypot, which costs several times more, twice per pair solve; no overflow here).
    Superquadric g{r * s_.grain.a, r * s_.grain.b, s_.grain_half_length,
                   s_.grain.n1,    s_.grain.n2,    0.0};
    const double r2 = r * section_rb_;
    g.rb = g.n1 == 2.0 ? std::max(r2, g.c) : std::sqrt(r2 * r2 + g.c * g.c) * (1.0 + 1e-12);
    return g;
  }
  /// 3D shaped grains: the bounding radius of the x–y section of the grain of radius r.
  double section_reach_of(double r) const { return r * section_rb_; }
  /// The solid volume of particle i (2D: its area).
  double grain_volume(std::size_t i) const;
  /// How many contacts at a time the force loop computes (contact/contact_lanes.hpp): 8 on an
  /// AVX-512 CPU, 4 on an AVX2 one, up to settings().lane_width, with Hertz, a half list, no
  /// periodic axis and the species table (at most 64 kinds of particle); else 0.
  int lane_width() const;
  bool uses_lane_contacts() const { return lane_width() > 0; }
  double kinetic_energy() const;
  double rotational_energy() const;
  double potential_energy() const;  // −Σ m g·x
  /// Bytes held by the particle and list arrays (capacity).
  std::size_t memory_bytes() const;
  void save_state(BinaryWriter& out) const;
  void load_state(BinaryReader& in);
  /// One rank's share of a whole system's checkpoint (save_state's format, or a distributed
  /// run's, the same), read by streaming: `choice` cuts from every position and says which
  /// particles to keep. Of the whole system only a bit per particle (kept or not) is held, the
  /// list's arrays read side by side. Sets the clock and ids as load_state does and hands
  /// back the kept particles, in the file's order, with their wall histories and their pair
  /// histories with a history (both ways, as owned_pair_histories), for adopt_owned
  /// (dem_checkpoint_share.cpp).
  void load_state_share(BinaryReader& in, const ShareChoice<D>& choice, Particles<D>& p,
                        std::vector<ContactHistory<D>>& wall_hist, PairHistories<D>& pairs);
  /// What a set-up by bricks needs of a whole system's state before it reads a share
  /// (load_state_share): where its positions and radii lie in the file (`places`, if given:
  /// count, x_data, r_data; StateOnDisk::sweep reads them); returns the total mass, summed in
  /// the file's order. With `to_end` the rest of the state is read through too, keeping
  /// nothing, so that a damaged or truncated file throws RunError (dem_checkpoint_share.cpp).
  double scan_state(BinaryReader& in, StateOnDisk<D>* places, bool to_end);

  // --- domain decomposition (parallel/dem_domain.hpp) ----------------------------------------
  /// Hands the list builds to `link` (none: back to this system alone).
  void set_domain_link(DomainLink<D>* link) { link_ = link; }
  /// The pair histories of the owned particles, from the current list (none without one).
  PairHistories<D> owned_pair_histories() const;
  /// How many pairs of the current list each owned particle takes part in (all zero without
  /// a list).
  std::vector<std::uint32_t> owned_pair_counts() const;
  /// The wall histories of particle i (walls().count() of them).
  const ContactHistory<D>* wall_histories(std::size_t i) const {
    return wall_hist_.data() + i * walls_.count();
  }
  /// Moves the particle arrays and wall histories (ghosts included, last) out into `p` and
  /// `wall_hist`, leaving no particles until adopt_owned: a migration keeps its particles in
  /// the same arrays rather than in copies.
  void release_particles(Particles<D>& p, std::vector<ContactHistory<D>>& wall_hist) {
    p = std::move(p_);
    p_ = Particles<D>{};
    wall_hist = std::move(wall_hist_);
    wall_hist_.clear();
    ghosts_ = 0;
  }
  /// Replaces the particles by the owned ones `p` (no ghosts yet), with their wall histories
  /// (particle-major) and pair histories, which the next list build carries over; reorders
  /// them for locality when a reorder is due.
  void adopt_owned(Particles<D>&& p, std::vector<ContactHistory<D>>&& wall_hist,
                   PairHistories<D>&& pairs);
  /// Appends the ghosts `g` after the owned particles and builds the list: rows of owned
  /// particles only, with their pairs among themselves and with ghosts.
  void adopt_ghosts(const Particles<D>& g);
  /// The state's first section (the clock and the flags of save_state's format) and its last
  /// (the periodic axes, if any): a distributed run writes the arrays between them, gathered
  /// (DistributedDemSimulation::save_state).
  void write_state_head(BinaryWriter& out, bool list_valid, bool forces_valid) const;
  void write_state_tail(BinaryWriter& out) const;

  /// Gives back the particles, their wall histories and the list, memory and all, leaving no
  /// particles until adopt_owned: a restart on ranks reads its checkpoint's share after the
  /// set-up's, which then need not be held beside it.
  void release_share() {
    p_ = Particles<D>{};
    ghosts_ = 0;
    wall_hist_ = {};
    list_.release();
    list_valid_ = false;
    for (auto* v : {&prev_index_, &perm_, &wall_mask_}) v->clear();
    x_build_ = {};
    q_build_ = {};
    build_shape_ = {};
    build_extent_ = {};
    shrink_memory();
  }
  /// Gives back the capacity of the particle and list arrays beyond their sizes (after a domain
  /// decomposition leaves this rank a share of a whole system).
  void shrink_memory() {
    p_.for_each_field([](auto& a) { a.shrink_to_fit(); });
    list_.shrink_memory();
    for (auto* v : {&prev_index_, &perm_, &wall_mask_}) v->shrink_to_fit();
    x_build_.shrink_to_fit();
    wall_hist_.shrink_to_fit();
    scratch_h_.clear();
    scratch_h_.shrink_to_fit();
    scratch_.clear();
    scratch_.shrink_to_fit();
  }

  /// Forces a list rebuild at the next step (and a reorder if `reorder`).
  void force_rebuild(bool reorder) {
    list_valid_ = false;
    force_reorder_ = reorder;
  }

 private:
  /// The periodic boundaries a checkpoint records (save_state's last section), against the
  /// case's: a RunError if they differ.
  void check_periodic_state(BinaryReader& in) const;
  /// save_state's first section: the dimension (checked), the clock, the build count, the next
  /// id and whether the forces were valid; returns whether the list was.
  bool load_clock_state(BinaryReader& in);
  void invalidate() {
    list_valid_ = false;
    forces_valid_ = false;
    turns_valid_ = false;
  }
  /// Shaped grains: each grain's rotation (cos, sin of its angle), computed once per step;
  /// call outside parallel regions, before turns_ is read.
  void refresh_turns() const {
    if constexpr (D == 2) {
      if (!shaped() || turns_valid_) return;
      turns_.resize(p_.size());
      for (std::size_t i = 0; i < p_.size(); ++i) turns_[i] = Turn2(p_.q[i]);
      turns_valid_ = true;
    }
  }
  /// The state in save_state's format, from the given particles, list, build positions and
  /// orientations, and wall histories (this system's or a gathered whole system's).
  void write_state(BinaryWriter& out, bool list_valid, bool forces_valid, const Particles<D>& p,
                   const ContactList<D>& list, const std::vector<Vec<D>>& x_build,
                   const std::vector<Orientation<D>>& q_build,
                   const std::vector<ContactHistory<D>>& wall_hist) const;
  void rebuild();
  /// The grid and the list (rows of the owned particles), history carried from the previous
  /// list through prev_index_.
  void build_list();
  void reorder();
  /// Forces and torques at the current positions; with `kick`, may also do the second half
  /// kick (returns whether it did).
  bool compute_forces(bool kick);
  template <class Law, bool Periodic, bool Species, bool Shaped>
  bool compute_forces_with(bool kick);
  /// Half kick of velocity Verlet (PHYSICS.md §1) with the current force, gravity and drag;
  /// 3D shaped grains: of their angular momentum, and with `turn` then their free rotation over
  /// the step (rigid_rotation.hpp).
  GRANFLOW_DEM_INLINE void half_kick(std::size_t i, bool turn = false) {
    const double h = 0.5 * s_.time_step;
    p_.v[i] += (p_.f[i] * p_.inv_m[i] + s_.gravity - s_.viscous_damping * p_.v[i]) * h;
    if constexpr (D == 3) {
      if (shaped()) {
        rigid_kick(i, turn);
        return;
      }
    }
    p_.w[i] += p_.t[i] * (p_.inv_i[i] * h);
  }
  /// 3D shaped grain i: L = R I Rᵀ ω from its world angular velocity ω (p_.w), L += Δt/2 T,
  /// with `turn` the free rotation of q over Δt, then ω = R I⁻¹ Rᵀ L (so ω stays the world
  /// angular velocity, what the contacts and the ghosts of a decomposition use).
  void rigid_kick(std::size_t i, bool turn) {
    if constexpr (D == 3) {
      const Vec3& inv = p_.inv_ip[i];
      const Vec3 ip{{1.0 / inv[0], 1.0 / inv[1], 1.0 / inv[2]}};
      Quaternion q = quaternion_of(p_.q[i]);
      Vec3 L = angular_momentum(q, p_.w[i], ip);
      rotation_half_kick(L, p_.t[i], s_.time_step);
      if (turn) {
        free_rotation_step(q, L, ip, s_.time_step);
        p_.q[i] = Orientation<3>{q.w, q.x, q.y, q.z};
      }
      p_.w[i] = angular_velocity(q, L, ip);
    } else {
      (void)i, (void)turn;
    }
  }
  static Quaternion quaternion_of(const Orientation<3>& q) {
    return Quaternion{q[0], q[1], q[2], q[3]};
  }
  /// 3D shaped grain i: a bound on how far any point of its surface has moved since the list
  /// build, |Δx| + |R_Δ p − p| over the grain with R_Δ = R_build⁻¹ R the turn since then, about
  /// the body axis u by θ: |R_Δ p − p| = 2 sin(θ/2) |p × u| <= 2 sin(θ/2) (r_xy + c |ẑ × u|) with
  /// r_xy the section's bounding radius, i.e. 2 (r_xy |v| + c |v_xy|) for the vector part v of
  /// q_build* q.
  double surface_moved(std::size_t i) const {
    if constexpr (D == 3) {
      const Quaternion dq = quaternion_of(q_build_[i]).conjugate() * quaternion_of(p_.q[i]);
      const double vxy = std::sqrt(dq.x * dq.x + dq.y * dq.y);
      const double v = std::sqrt(dq.x * dq.x + dq.y * dq.y + dq.z * dq.z);
      const double c = fixed_length() ? s_.grain_half_length : p_.r[i] * s_.grain.c;
      return norm(separation(p_.x[i], x_build_[i])) +
             2.0 * (section_reach_of(p_.r[i]) * v + c * vxy);
    } else {
      (void)i;
      return 0.0;
    }
  }
  /// Rods of one length (DemSettings::grain_half_length).
  bool fixed_length() const { return D == 3 && s_.grain_half_length > 0.0; }
  /// The list cut-off of the pair (i, j) without the skin: the sum of their reaches.
  double pair_reach(double ri, double rj, double factor) const {
    if (D == 3 && shaped() && fixed_length()) return reach_of(ri) + reach_of(rj);
    return (ri + rj) * factor;
  }
  template <class Law, bool Periodic, bool Species, bool Shaped>
  bool pair_force(std::size_t i, std::size_t j, ContactHistory<D>& h, WarmStart* warm, Vec<D>& f,
                  Rot<D>& ti, Rot<D>& tj) const;
  /// The contact geometry of shaped grains i and j (d = x_i − x_j, the minimum image), from
  /// and into the pair's warm start if given.
  ShapeContact<D> shaped_pair_geometry(std::size_t i, std::size_t j, const Vec<D>& d,
                                       WarmStart* warm = nullptr) const;
  /// The contact geometry of shaped grain i with wall w (from its query at the bounding
  /// radius, c).
  ShapeContact<D> shaped_wall_geometry(std::size_t i, int w, const WallContact<D>& c) const;
  /// Counts one shaped contact solve on the calling thread: a pair's unless rejected by its
  /// bounding boxes, a drum contact's always (the wall query has culled the grains out of reach).
  void count_solve(const ShapeContact<D>& c, bool drum = false) const;
  /// Calls f(w, contact, history) for each wall w touching particle i, in wall order (the
  /// culled ones only); zeroes the history of the walls asked that do not touch.
  template <class F>
  void for_each_touching_wall(std::size_t i, F&& f);
  template <class Law, bool Shaped>
  void wall_forces(std::size_t i, Vec<D>& f, Rot<D>& t);
  /// Where a half-list row loop adds forces and torques: rows below `split` (the chunk's own;
  /// every row on one thread) in f and t, later chunks' rows in the chunk's halo, at index
  /// j − split (update_chunks).
  struct ForceSink {
    Vec<D>* f;
    Rot<D>* t;
    std::int64_t split;
    Vec<D>* halo_f;
    Rot<D>* halo_t;
    /// The reaction of a pair force on partner j (j > the row): −f and its own torque.
    /// Without `Halo` (one thread) every row is below `split`.
    template <bool Halo>
    GRANFLOW_DEM_INLINE void partner(std::size_t j, const Vec<D>& df, const Rot<D>& dt) const {
      const auto jj = static_cast<std::int64_t>(j);
      if (!Halo || jj < split) {
        f[j] -= df;
        t[j] += dt;
      } else {
        halo_f[jj - split] -= df;
        halo_t[jj - split] += dt;
      }
    }
  };
  /// Rows [lo, hi) of the half-list loop one contact at a time, forces added to `sink`.
  template <class Law, bool Periodic, bool Species, bool Shaped, bool Halo>
  void scalar_rows(std::int64_t lo, std::int64_t hi, const ForceSink& sink);
  /// Rows [lo, hi) of the half-list Hertz loop with the species table, four (AVX2) or eight
  /// (AVX-512) touching contacts at a time (lane_rows.inc), their forces added to `sink` in the
  /// scalar loop's order (walls included).
  template <class Law, bool Halo>
  [[gnu::target("avx2")]] void lane_rows_avx2(std::int64_t lo, std::int64_t hi,
                                              const ForceSink& sink);
  template <class Law, bool Halo>
  [[gnu::target("avx512f,avx512dq")]] void lane_rows_avx512(std::int64_t lo, std::int64_t hi,
                                                            const ForceSink& sink);
  /// The chunks of rows of the half list on several threads (chunks_) and their halos.
  void update_chunks();
  /// Threaded loops over rows go by chunks of about kChunkRows rows: small enough for the
  /// queue to even out the threads' work, large enough that a halo (about one layer of cells,
  /// reorder) stays a fraction of the chunk.
  static constexpr std::int64_t kChunkRows = 512;
  int threads() const {
    // A shaped grain's step costs some thirty disks' (docs/dem.md Shaped grains): threads pay
    // from a thirtieth of the disks' threshold.
    const std::size_t min = shaped() ? s_.parallel_min_particles / 30 : s_.parallel_min_particles;
    if (p_.size() < min) return 1;
    return s_.threads > 0 ? s_.threads : omp_get_max_threads();
  }
  /// x_a − x_b, as the minimum image on periodic axes.
  Vec<D> separation(const Vec<D>& a, const Vec<D>& b) const {
    Vec<D> d = a - b;
    s_.periodic.minimum_image(d);  // no-op without periodic axes
    return d;
  }
  void check_periodic_lengths() const;
  /// The species table (species_), updated with each list build.
  void update_species() {
    species_.update(p_.r, p_.m, p_.inv_roll, p_.mat, materials_.size(), threads());
  }
  /// R*, m* and I_r of the pair (i, j) (species_table.hpp's pair_constants).
  GRANFLOW_DEM_INLINE void pair_constants(std::size_t i, std::size_t j, double& r_eff,
                                          double& m_eff, double& i_r) const {
    dem::pair_constants(p_.r[i], p_.r[j], p_.m[i], p_.m[j], p_.inv_roll[i], p_.inv_roll[j], r_eff,
                        m_eff, i_r);
  }
  /// Wall culling: which walls each particle must be asked about until the next list build.
  void update_wall_mask();

  DemSettings<D> s_;
  std::vector<Material> materials_;
  std::vector<PairParams> pair_;  // materials × materials
  std::vector<PairParams> wall_;  // per particle material
  Particles<D> p_;
  WallSet<D> walls_;
  std::uint32_t next_id_ = 0;
  double time_ = 0.0;
  std::int64_t step_ = 0;
  std::int64_t builds_ = 0;
  bool list_valid_ = false, forces_valid_ = false, force_reorder_ = false;
  double force_seconds_ = 0.0;
  std::size_t ghosts_ = 0;         // the last ghosts_ particles are ghosts (owned())
  DomainLink<D>* link_ = nullptr;  // a domain decomposition, if any

  // Verlet list (CSR) and its history, carried over from the previous list at each build.
  CellGrid<D> grid_;
  ContactList<D> list_;
  std::vector<std::uint32_t> prev_index_, perm_;  // reorder: old index of each row
  std::vector<Vec<D>> x_build_;
  // 3D shaped grains: orientations at the list build, and each grain's shape and half-extents
  // along the world axes there (enlarged by skin/2), for the list's box test.
  std::vector<Orientation<D>> q_build_;
  std::vector<Superquadric> build_shape_;
  std::vector<Vec3> build_extent_;
  std::vector<ContactHistory<D>> wall_hist_;  // particle-major, walls_.count() per particle
  // Per particle, bit w: wall w was within R_i + skin of the build position (see
  // update_wall_mask); walls in always_walls_ (moved, or across a periodic axis) are always
  // asked. Used only with at most 32 walls.
  std::vector<std::uint32_t> wall_mask_;
  std::uint32_t always_walls_ = ~std::uint32_t{0}, moved_walls_ = 0;
  SpeciesTable species_;

  // Per-thread scratch of lane_rows: a block's touching entries, row ends and results.
  struct LaneScratch {
    std::vector<std::uint32_t> k, row, row_end;  // touching entries, their rows, row ends
    std::vector<Vec<D>> f;
    std::vector<Rot<D>> ti, tj;
    // The block's touching walls, in wall_forces' order: row, wall, geometry, results.
    std::vector<std::uint32_t> wall_row, wall_id, wall_end;
    std::vector<WallContact<D>> wall_contact;
    std::vector<Vec<D>> wall_f;
    std::vector<Rot<D>> wall_t;
  };
  std::vector<LaneScratch> lane_scratch_;
  // Half list on several threads: the chunks of rows (update_chunks), and their halos of
  // reactions on later rows, halo_f_ and halo_t_ (entries chunks_.halo_at(c) … for chunk c).
  HaloChunks chunks_;
  std::vector<Vec<D>> halo_f_;
  std::vector<Rot<D>> halo_t_;
  // Permutation scratch (reorder), bytes for an array of any field.
  std::vector<std::byte> scratch_;
  std::vector<ContactHistory<D>> scratch_h_;
  // Shaped grains: the contact solves counted per thread (each on its own cache line).
  struct alignas(64) ShapeCounts {
    ShapeSolveStats s;
  };
  mutable std::vector<ShapeCounts> shape_counts_;
  mutable std::vector<Turn2> turns_;
  mutable bool turns_valid_ = false;
  double eq_factor_ = 1.0;   // equivalent_radius_factor
  double section_rb_ = 1.0;  // 3D: the bounding radius of the unit grain's x–y section
};

extern template class DemSystem<2>;
extern template class DemSystem<3>;

}  // namespace granflow::dem

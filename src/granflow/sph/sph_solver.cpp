#include "granflow/sph/sph_solver.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <tuple>

#include "granflow/core/chunk_layout.hpp"
#include "granflow/core/error.hpp"
#include "granflow/sph/artificial_stress.hpp"
#include "granflow/sph/artificial_viscosity.hpp"
#include "granflow/sph/pair_terms.hpp"

namespace granflow::sph {

namespace {
constexpr double kMinDet = 0.2;  // below: no renormalisation of the velocity gradient
// Total-Lagrangian: B⁰ of the initial lattice, which a corner particle (det B⁰ = 0.14 at
// h = 1.2Δx) still inverts well; only a particle without a neighbouring quadrant falls below.
constexpr double kMinDetReference = 0.05;
// Kinematic pass accumulators: drho, Lxx, Lxy, Lyx, Lyy, then Bxx, Bxy, Byx, Byy with the
// renormalisation, then the stress diffusion's xx, yy, zz, xy with it.
constexpr int kFields = 13;
constexpr int kBaseFields = 5, kTensorFields = 4;
// The stress diffusion's first accumulator: after B's where the pass renormalises.
constexpr int first_diffusion_field(bool with_b) {
  return kBaseFields + (with_b ? kTensorFields : 0);
}
// Rows per chunk of the pair loops at least (update_chunks): small enough for two or three
// threads to split the chunks evenly at N ≈ 10³, where a halo (the rows within the cut-off
// beyond the chunk, about three layers) is about one chunk.
constexpr std::int64_t kChunkRows = 96;
// A row's particle work (stress update, return, pair inputs) in pairs' worth, for the split of
// the chunks to the threads.
constexpr double kRowCost = 6.0;
// Values per row that the ranks share after the update (advanced_values) and after the
// momentum pass (kicked_values).
constexpr int kAdvancedValues = 25, kKickedValues = 4;

// a[k] = a[perm[k]] for k < perm.size() (a may be longer: the rest is kept).
template <class T>
void permute(std::vector<T>& a, const std::vector<std::uint32_t>& perm, std::vector<T>& scratch) {
  scratch.resize(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) scratch[k] = a[perm[k]];
  std::copy(scratch.begin(), scratch.end(), a.begin());
}
}  // namespace

void SphState::resize(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &rho, &sxx, &syy, &szz, &sxy}) v->assign(n, 0.0);
}

SphSolver::SphSolver(SphScene scene, const SphParams& params)
    : scene_(std::move(scene)), params_(params) {
  n_ = scene_.position.size();
  nb_ = scene_.boundary_position.size();
  nt_ = n_ + nb_;
  if (scene_.spacing_x <= 0.0 || scene_.spacing_y <= 0.0)
    throw InputError("SPH scene: the particle spacing must be positive");
  if (scene_.velocity.size() != n_ || scene_.stress.size() != n_)
    throw InputError("SPH scene: velocity and stress must have one entry per particle");
  if (scene_.clamped.empty()) scene_.clamped.assign(n_, 0);
  if (scene_.boundary_normal.size() != nb_ || scene_.boundary_motion.size() != nb_)
    throw InputError("SPH scene: boundary normals and motions must have one entry per particle");
  if (params_.total_lagrangian) {
    if (nb_ > 0)
      throw InputError(
          "SPH: the total-Lagrangian formulation is for elastic bodies held by clamped "
          "particles; it takes no boundary particles");
    if (params_.artificial_stress != 0.0)
      throw InputError(fmt::format(
          "SPH: artificial stress {} with the total-Lagrangian formulation; allowed: 0 (a "
          "Lagrangian kernel has no tensile instability)",
          params_.artificial_stress));
    if (params_.stress_diffusion != 0.0)
      throw InputError(fmt::format(
          "SPH: stress diffusion {} with the total-Lagrangian formulation; allowed: 0 (its "
          "kernel sums are over the reference configuration)",
          params_.stress_diffusion));
    // Consistency in the reference configuration needs B⁰ in both the gradient and momentum.
    params_.gradient_correction = params_.momentum_correction = true;
  }

  kernel_ = WendlandC2<2>(params_.smoothing_ratio * scene_.spacing_x);
  mass_ = params_.density * scene_.spacing_x * scene_.spacing_y;
  sound_speed_ = std::sqrt(params_.youngs_modulus / params_.density);  // c = √(E/ρ0)
  w_dp_ = kernel_.value(std::sqrt(scene_.spacing_x * scene_.spacing_y));
  skin_ = params_.skin_ratio * kernel_.h;
  cutoff_ = kernel_.support + skin_;
  threads_ = params_.threads > 0 ? params_.threads : omp_get_max_threads();
  extrema_.resize(static_cast<std::size_t>(std::max(1, threads_)));
  viscosity_ =
      MonaghanViscosity(kernel_.h, params_.viscosity_alpha, params_.viscosity_beta, sound_speed_);
  switch_floor_ = balsara_floor(sound_speed_, kernel_.h);
  wall_rule_ = {params_.wall_slip, params_.wall_friction,
                1.0 / std::max(params_.wall_slip_speed, 1e-12)};

  u_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    u_.x[i] = scene_.position[i][0];
    u_.y[i] = scene_.position[i][1];
    u_.vx[i] = scene_.clamped[i] ? 0.0 : scene_.velocity[i][0];
    u_.vy[i] = scene_.clamped[i] ? 0.0 : scene_.velocity[i][1];
    u_.rho[i] = params_.density;
    u_.sxx[i] = scene_.stress[i].xx;
    u_.syy[i] = scene_.stress[i].yy;
    u_.szz[i] = scene_.stress[i].zz;
    u_.sxy[i] = scene_.stress[i].xy;
  }
  mid_.resize(n_);
  eps_p_.assign(n_, 0.0);
  opening_.assign(n_, 0.0);
  contact_rho_.assign(n_, params_.density);
  yielding_.assign(n_, 0);
  has_rotating_ = std::any_of(scene_.boundary_motion.begin(), scene_.boundary_motion.end(),
                              [](BoundaryMotion m) { return m == BoundaryMotion::rotating; });
  const bool has_gate = std::any_of(scene_.boundary_motion.begin(), scene_.boundary_motion.end(),
                                    [](BoundaryMotion m) { return m == BoundaryMotion::gate; });
  gate_present_ = has_gate && params_.gate_removal_time > 0.0;

  for (auto* v : {&px_, &py_, &pvx_, &pvy_, &cvx_, &cvy_, &avx_, &avy_, &prho_, &pvol_, &mxx_,
                  &mxy_, &myx_, &myy_, &rxx_, &ryy_, &rxy_})
    v->assign(nt_, 0.0);
  has_r_.assign(nt_, 0);
  visc_switch_.assign(n_, 1.0);
  bnx_.assign(nb_, 0.0);
  bny_.assign(nb_, 0.0);
  acc_.assign(kFields * n_, 0.0);
  id_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) id_[i] = static_cast<std::uint32_t>(i);
  clamped_ = scene_.clamped;
  rate_rho_.assign(n_, 0.0);
  diffusion_rate_.assign(n_, PlaneStress{});
  ax_.assign(n_, 0.0);
  ay_.assign(n_, 0.0);
  vel_grad_.assign(n_, VelocityGradient{});
  binv_.assign(n_, VelocityGradient{1.0, 0.0, 0.0, 1.0});
  def_grad_.assign(n_, VelocityGradient{1.0, 0.0, 0.0, 1.0});
  x_build_.assign(nt_, 0.0);
  y_build_.assign(nt_, 0.0);
  bstart_.assign(nb_ + 1, 0);

  update_boundary_positions(time_);
  rebuild_pairs();
  // The first kick needs a⁰, with the renormalisation B⁻¹ of the initial positions.
  kinematics(u_, time_);
  accelerations(u_, time_);
}

double SphSolver::drum_angle(double t) const {
  const double w = params_.angular_velocity, ts = params_.spin_up_time;
  if (ts <= 0.0) return w * t;
  if (t < ts) return 0.5 * w * t * t / ts;
  return w * (t - 0.5 * ts);
}

double SphSolver::drum_rate(double t) const {
  const double ts = params_.spin_up_time;
  if (ts <= 0.0 || t >= ts) return params_.angular_velocity;
  return params_.angular_velocity * t / ts;
}

Vec2 SphSolver::boundary_position(std::size_t b) const {
  return {{px_[n_ + b], py_[n_ + b]}};
}

bool SphSolver::boundary_active(std::size_t b) const {
  return gate_present_ || scene_.boundary_motion[b] != BoundaryMotion::gate;
}

void SphSolver::update_boundary_positions(double t) {
  if (!has_rotating_ && boundaries_placed_) return;
  boundaries_placed_ = true;
  const double th = drum_angle(t);
  const double c = std::cos(th), s = std::sin(th);
  for (std::size_t b = 0; b < nb_; ++b) {
    const Vec2& p = scene_.boundary_position[b];
    const Vec2& nrm = scene_.boundary_normal[b];
    if (scene_.boundary_motion[b] == BoundaryMotion::rotating) {
      px_[n_ + b] = c * p[0] - s * p[1];
      py_[n_ + b] = s * p[0] + c * p[1];
      bnx_[b] = c * nrm[0] - s * nrm[1];
      bny_[b] = s * nrm[0] + c * nrm[1];
    } else {
      px_[n_ + b] = p[0];
      py_[n_ + b] = p[1];
      bnx_[b] = nrm[0];
      bny_[b] = nrm[1];
    }
  }
}

void SphSolver::rebuild_pairs() {
  for (std::size_t i = 0; i < n_; ++i) {
    x_build_[i] = u_.x[i];
    y_build_[i] = u_.y[i];
  }
  for (std::size_t k = n_; k < nt_; ++k) {
    x_build_[k] = px_[k];
    y_build_[k] = py_[k];
  }
  reorder();
  build_from_reference();
}

void SphSolver::reorder() {
  // Total-Lagrangian: the pairs and the order of the initial configuration, for good.
  if (params_.total_lagrangian) return;
  by_id_valid_ = false;
  order_points_.resize(n_);
  for (std::size_t s = 0; s < n_; ++s) order_points_[id_[s]] = {{x_build_[s], y_build_[s]}};
  // Layers half a cut-off wide: a row's later partners then lie within about 1.5 cut-offs of
  // layers, which bounds the chunks' halos; the grid bins by id, so the order depends on the
  // positions alone.
  order_grid_.build(order_points_, 0.5 * cutoff_);
  order_grid_.points_in_layer_order(order_);
  slot_of_.resize(n_);
  for (std::size_t s = 0; s < n_; ++s) slot_of_[id_[s]] = static_cast<std::uint32_t>(s);
  perm_.resize(n_);
  for (std::size_t k = 0; k < n_; ++k) perm_[k] = slot_of_[order_[k]];
  for (auto* v : {&u_.x, &u_.y, &u_.vx, &u_.vy, &u_.rho, &u_.sxx, &u_.syy, &u_.szz, &u_.sxy,
                  &eps_p_, &opening_, &contact_rho_, &x_build_, &y_build_, &ax_, &ay_})
    permute(*v, perm_, scratch_d_);
  permute(yielding_, perm_, scratch_u8_);
  permute(clamped_, perm_, scratch_u8_);
  permute(vel_grad_, perm_, scratch_t_);
  permute(binv_, perm_, scratch_t_);
  permute(def_grad_, perm_, scratch_t_);
  id_.assign(order_.begin(), order_.end());
}

void SphSolver::build_from_reference() {
  // The list is a function of the reference positions only, so a restart rebuilds it exactly.
  grid_points_.clear();
  grid_index_.clear();
  for (std::size_t k = 0; k < nt_; ++k) {
    if (k >= n_ && !boundary_active(k - n_)) continue;
    grid_points_.push_back({{x_build_[k], y_build_[k]}});
    grid_index_.push_back(static_cast<std::uint32_t>(k));
  }
  grid_.build(grid_points_, cutoff_);
  row_start_.resize(n_ + 1);
  row_start_[0] = 0;
  pair_j_.clear();
  const double cut2 = cutoff_ * cutoff_;
  for (std::size_t i = 0; i < n_; ++i) {
    const Vec2 p{{x_build_[i], y_build_[i]}};
    grid_.for_each_near(p, [&](std::uint32_t g) {
      const std::uint32_t j = grid_index_[g];
      if (j < n_ && j <= i) return;
      const double dx = p[0] - x_build_[j], dy = p[1] - y_build_[j];
      if (dx * dx + dy * dy >= cut2) return;
      pair_j_.push_back(j);
    });
    row_start_[i + 1] = static_cast<std::uint32_t>(pair_j_.size());
  }
  // Boundary -> material neighbours (transposed), for the ghost values.
  std::fill(bstart_.begin(), bstart_.end(), 0u);
  for (std::uint32_t j : pair_j_)
    if (j >= n_) ++bstart_[j - n_ + 1];
  for (std::size_t b = 0; b < nb_; ++b) bstart_[b + 1] += bstart_[b];
  bitems_.resize(bstart_[nb_]);
  cursor_.assign(bstart_.begin(), bstart_.end() - 1);
  for (std::size_t i = 0; i < n_; ++i)
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p)
      if (pair_j_[p] >= n_) bitems_[cursor_[pair_j_[p] - n_]++] = static_cast<std::uint32_t>(i);
  // The listed boundary particles by their first material neighbour (bitems_ lists each one's
  // neighbours by increasing row): a thread takes those of its own rows (boundary_ghosts).
  ghost_list_.clear();
  for (std::size_t b = 0; b < nb_; ++b)
    if (bstart_[b + 1] > bstart_[b]) ghost_list_.push_back(static_cast<std::uint32_t>(b));
  std::ranges::stable_sort(ghost_list_, {}, [&](std::uint32_t b) { return first_neighbour(b); });
  update_chunks();
  ++rebuilds_;
}

void SphSolver::update_chunks() {
  const auto n = static_cast<std::int64_t>(n_);
  // Chunks of at least twice the list's bandwidth (the farthest later partner of a row), so
  // that a row gets about one halo, and at least 16 for the split to the threads: the layers
  // hold more particles as N grows.
  std::int64_t band = 0;
  for (std::int64_t i = 0; i < n; ++i)
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p)
      if (pair_j_[p] < n_) band = std::max<std::int64_t>(band, pair_j_[p] - i);
  const std::int64_t rows = std::max(kChunkRows, std::min(2 * band, n / 16));
  const std::int64_t nc = chunk_count(n, rows);
  chunk_row_.resize(nc + 1);
  for (std::int64_t c = 0; c <= nc; ++c) chunk_row_[c] = chunk_row(n, nc, c);
  chunk_reach_.resize(nc);
  chunk_cost_.resize(nc + 1);
  chunk_cost_[0] = 0.0;
  for (std::int64_t c = 0; c < nc; ++c) {
    const std::int64_t lo = chunk_row_[c], hi = chunk_row_[c + 1];
    std::int64_t reach = hi;
    for (std::uint32_t p = row_start_[lo]; p < row_start_[hi]; ++p)
      if (pair_j_[p] < n_) reach = std::max<std::int64_t>(reach, pair_j_[p] + 1);
    chunk_reach_[c] = reach;
    chunk_cost_[c + 1] = chunk_cost_[c] + static_cast<double>(row_start_[hi] - row_start_[lo]) +
                         kRowCost * static_cast<double>(hi - lo);
  }
  halos_.build(chunk_row_, chunk_reach_);
  halo_.resize(kFields * static_cast<std::size_t>(halos_.size()));
  chunk_done_.assign(nc, 0);
  assign_rank_chunks();
}

void SphSolver::assign_rank_chunks() {
  const int nc = static_cast<int>(chunk_row_.size()) - 1;
  const int nr = ranks_ != nullptr ? ranks_->ranks() : 1;
  rank_chunk_.resize(nr + 1);
  for (int r = 0; r < nr; ++r) rank_chunk_[r] = split_chunks(0, nc, r, nr).first;
  rank_chunk_[nr] = nc;
}

void SphSolver::share_over_ranks(RankExchange* exchange) {
  ranks_ = exchange != nullptr && exchange->ranks() > 1 ? exchange : nullptr;
  assign_rank_chunks();
}

std::pair<std::size_t, std::size_t> SphSolver::own_rows() const {
  const int me = ranks_ != nullptr ? ranks_->rank() : 0;
  return {chunk_begin(rank_chunk_[me]), chunk_begin(rank_chunk_[me + 1])};
}

void SphSolver::mark_done(int c, std::uint64_t pass) {
  const std::atomic_ref<std::uint64_t> done(chunk_done_[c]);
  done.store(pass, std::memory_order_release);
  done.notify_all();  // no system call unless a thread waits
}

void SphSolver::wait_done(int u, std::uint64_t pass) {
  // Spins a little, then sleeps until mark_done (a busy machine may have descheduled the
  // thread that computes it).
  const std::atomic_ref<std::uint64_t> done(chunk_done_[u]);
  for (std::uint64_t v = done.load(std::memory_order_acquire); v != pass;
       v = done.load(std::memory_order_acquire))
    done.wait(v, std::memory_order_acquire);
}

template <class Finish>
void SphSolver::finish_chunks(int c0, int c1, std::uint64_t pass, Finish&& finish) {
  // Chunk c's rows are read (as partners) and added to (halos) by chunks first_source[c] … c
  // only. Those of this thread are done; so first the chunks reached by no other thread's,
  // then the others, each once the other threads' chunks that reach it are done.
  for (int c = c0; c < c1; ++c)
    if (halos_.first_source[c] >= c0) finish(c);
  for (int c = c0; c < c1; ++c) {
    if (halos_.first_source[c] >= c0) continue;
    for (int u = halos_.first_source[c]; u < c0; ++u) wait_done(u, pass);
    finish(c);
  }
}

std::pair<int, int> SphSolver::split_chunks(int lo, int hi, int part, int parts) const {
  const auto bound = [&](int t) {
    if (t <= 0) return lo;
    if (t >= parts) return hi;
    const double target = chunk_cost_[lo] + (chunk_cost_[hi] - chunk_cost_[lo]) * t / parts;
    const auto at =
        std::lower_bound(chunk_cost_.begin() + lo, chunk_cost_.begin() + hi + 1, target);
    return std::min(static_cast<int>(at - chunk_cost_.begin()), hi);
  };
  return {bound(part), bound(part + 1)};
}

std::pair<int, int> SphSolver::thread_chunks(int tid, int threads) const {
  const int me = ranks_ != nullptr ? ranks_->rank() : 0;
  return split_chunks(rank_chunk_[me], rank_chunk_[me + 1], tid, threads);
}

std::pair<int, int> SphSolver::thread_all_chunks(int tid, int threads) const {
  return split_chunks(0, static_cast<int>(chunk_row_.size()) - 1, tid, threads);
}

void SphSolver::share_halos(std::uint64_t pass, int fields) {
  const int me = ranks_->rank(), nr = ranks_->ranks();
  for (int c = rank_chunk_[me]; c < rank_chunk_[me + 1]; ++c) wait_done(c, pass);
  // Rank r sends the halos of its chunks from the first one that reaches beyond its rows: the
  // halos of the others end within them. Halos reach later rows only.
  const auto first_sent = [&](int r) {
    const int c0 = rank_chunk_[r], c1 = rank_chunk_[r + 1];
    int c = c0;
    while (c < c1 && halos_.end[c] <= chunk_row_[c1]) ++c;
    return c;
  };
  share_offsets_.resize(nr + 1);
  share_offsets_[0] = 0;
  for (int r = 0; r < nr; ++r)
    share_offsets_[r + 1] =
        share_offsets_[r] + fields * (halos_.at[rank_chunk_[r + 1]] - halos_.at[first_sent(r)]);
  share_buffer_.resize(static_cast<std::size_t>(share_offsets_[nr]));
  const auto hn = halos_.size();
  // Block r: field by field, the halo entries [at[first_sent(r)], at[rank_chunk_[r + 1]]).
  const auto copy = [&](int r, bool out) {
    const std::int64_t h0 = halos_.at[first_sent(r)], h1 = halos_.at[rank_chunk_[r + 1]];
    double* block = share_buffer_.data() + share_offsets_[r];
    for (int f = 0; f < fields; ++f) {
      double* halo = halo_.data() + f * hn;
      for (std::int64_t h = h0; h < h1; ++h, ++block) {
        if (out)
          *block = halo[h];
        else
          halo[h] = *block;
      }
    }
  };
  copy(me, true);
  ranks_->share(share_buffer_, share_offsets_);
  for (int r = 0; r < nr; ++r)
    if (r != me) copy(r, false);
  const int nc = static_cast<int>(chunk_row_.size()) - 1;
  for (int c = 0; c < nc; ++c)
    if (c < rank_chunk_[me] || c >= rank_chunk_[me + 1]) mark_done(c, pass);
}

template <class Values>
void SphSolver::share_rows(int k, Values&& values) {
  const int me = ranks_->rank(), nr = ranks_->ranks();
  // Block r: rank r's rows, k values each, row by row.
  share_offsets_.resize(nr + 1);
  for (int r = 0; r <= nr; ++r) share_offsets_[r] = k * chunk_row_[rank_chunk_[r]];
  share_buffer_.resize(static_cast<std::size_t>(share_offsets_[nr]));
  const auto rows = [&](int r) {
    return std::pair<std::size_t, std::size_t>{chunk_begin(rank_chunk_[r]),
                                               chunk_begin(rank_chunk_[r + 1])};
  };
  double* out = share_buffer_.data() + share_offsets_[me];
  for (std::size_t i = rows(me).first; i < rows(me).second; ++i)
    values(i, [&](double& v) { *out++ = v; });
  ranks_->share(share_buffer_, share_offsets_);
  for (int r = 0; r < nr; ++r) {
    if (r == me) continue;
    const double* in = share_buffer_.data() + share_offsets_[r];
    for (std::size_t i = rows(r).first; i < rows(r).second; ++i)
      values(i, [&](double& v) { v = *in++; });
  }
}

template <class Io>
void SphSolver::advanced_values(std::size_t i, Io&& io) {
  for (auto* v : {&u_.x, &u_.y, &u_.vx, &u_.vy, &u_.rho, &u_.sxx, &u_.syy, &u_.szz, &u_.sxy,
                  &eps_p_, &opening_, &contact_rho_})
    io((*v)[i]);
  double yielding = yielding_[i];
  io(yielding);
  yielding_[i] = static_cast<std::uint8_t>(yielding);
  for (auto* t : {&vel_grad_, &binv_, &def_grad_}) {
    VelocityGradient& g = (*t)[i];
    io(g.xx);
    io(g.xy);
    io(g.yx);
    io(g.yy);
  }
}

template <class Io>
void SphSolver::kicked_values(std::size_t i, Io&& io) {
  for (auto* v : {&ax_, &ay_, &u_.vx, &u_.vy}) io((*v)[i]);
}

SphSolver::RowExtrema SphSolver::row_extrema() const {
  RowExtrema e;
  if (extrema_step_ == step_) {
    // The threads' maxima over their own rows, taken as the last step ended: the loop below
    // would pull every row's cache lines to this core, from which its thread must take them
    // back (docs/performance.md Threads).
    for (int t = 0; t < extrema_threads_; ++t) {
      e.d2 = std::max(e.d2, extrema_[t].d2);
      e.v2 = std::max(e.v2, extrema_[t].v2);
    }
    return e;
  }
  for (std::size_t i = 0; i < n_; ++i) add_row_extrema(i, e);
  return e;
}

void SphSolver::maybe_rebuild(double dt) {
  if (params_.total_lagrangian) return;  // the pairs of the initial configuration, for good
  const RowExtrema e = row_extrema();
  double d2 = e.d2, v2 = e.v2;
  if (params_.angular_velocity != 0.0) {
    const double w = std::max(std::abs(drum_rate(time_)), std::abs(drum_rate(time_ + dt)));
    for (std::size_t b = 0; b < nb_; ++b) {
      if (scene_.boundary_motion[b] != BoundaryMotion::rotating) continue;
      const double dx = px_[n_ + b] - x_build_[n_ + b], dy = py_[n_ + b] - y_build_[n_ + b];
      d2 = std::max(d2, dx * dx + dy * dy);
      v2 = std::max(v2, w * w * (px_[n_ + b] * px_[n_ + b] + py_[n_ + b] * py_[n_ + b]));
    }
  }
  // Each side may move its displacement plus this step's travel (with margin): half the skin.
  if (std::sqrt(d2) + 2.0 * dt * std::sqrt(v2) > 0.5 * skin_) rebuild_pairs();
}

double SphSolver::next_time_step() const {
  if (params_.fixed_time_step > 0.0) return params_.fixed_time_step;
  // PHYSICS.md §2 Time integration: Δt = C_CFL h / (c + |v|max).
  return params_.cfl * kernel_.h / (sound_speed_ + max_speed());
}

SphSolver::GhostSums SphSolver::ghost_sums(std::size_t b, const SphState& u) const {
  const std::size_t k = n_ + b;
  const double xb = px_[k], yb = py_[k];
  GhostSums s;
  for (std::uint32_t a = bstart_[b]; a < bstart_[b + 1]; ++a) {
    const std::uint32_t i = bitems_[a];
    const double dx = xb - px_[i], dy = yb - py_[i];
    const double wk = kernel_.value(std::sqrt(dx * dx + dy * dy));
    if (wk == 0.0) continue;
    s.w += wk;
    const double rw = prho_[i] * wk;
    s.sxx += wk * u.sxx[i];
    s.syy += wk * u.syy[i];
    s.sxy += wk * u.sxy[i];
    s.rho += rw;
    s.vx += wk * pvx_[i];
    s.vy += wk * pvy_[i];
    s.rx += rw * dx;
    s.ry += rw * dy;
  }
  return s;
}

void SphSolver::boundary_ghosts(const SphState& u, double t) {
  const double w = drum_rate(t);
  const double wdot = (params_.spin_up_time > 0.0 && t < params_.spin_up_time)
                          ? params_.angular_velocity / params_.spin_up_time
                          : 0.0;
  const double gx = params_.gravity[0], gy = params_.gravity[1];
  const bool visc_normal = params_.wall_viscosity_normal;
  // Only boundary particles with listed material neighbours enter a pair. Each thread takes
  // those whose first material neighbour is one of its rows: their sums read mostly its own
  // rows, and its rows' pairs read them, so few cache lines cross between the cores (each
  // crossing costs a core-to-core latency, docs/performance.md Threads).
  int c0, c1;
  std::tie(c0, c1) = thread_all_chunks(omp_get_thread_num(), omp_get_num_threads());
  const auto first = [&](std::size_t row) {
    const auto by_row = [&](std::uint32_t b) { return std::size_t{first_neighbour(b)}; };
    return std::ranges::lower_bound(ghost_list_, row, {}, by_row) - ghost_list_.begin();
  };
  const std::int64_t q0 = first(chunk_begin(c0)), q1 = first(chunk_begin(c1));
  for (std::int64_t q = q0; q < q1; ++q) {
    const std::size_t b = ghost_list_[q];
    const std::size_t k = n_ + b;
    const double xb = px_[k], yb = py_[k];
    double vwx = 0.0, vwy = 0.0, awx = 0.0, awy = 0.0;
    if (scene_.boundary_motion[b] == BoundaryMotion::rotating) {
      vwx = -w * yb;  // Ω ẑ × r
      vwy = w * xb;
      awx = -w * w * xb - wdot * yb;  // centripetal + tangential acceleration
      awy = -w * w * yb + wdot * xb;
    }
    const GhostSums s = ghost_sums(b, u);
    // Without material neighbours: σ = 0, ρ = ρ0, v = v_w.
    double rho = params_.density;
    GhostStress sigma;
    Vec2 v{{vwx, vwy}};
    double avt = 0.0;  // tangential velocity of the wall particle in the artificial viscosity
    if (s.w > 0.0) {
      const double inv = 1.0 / s.w;
      const Vec2 rel{{s.vx * inv - vwx, s.vy * inv - vwy}};  // material velocity rel. wall
      // Viscosity on the wall-normal approach only: the wall particle moves with the material
      // along the wall, so the Monaghan term damps impacts but is no tangential drag ∝ α_Π c
      // (the wall friction is the ghost stress's job; docs/sph.md Run-out sensitivity).
      if (visc_normal) avt = rel[0] * (-bny_[b]) + rel[1] * bnx_[b];
      rho = s.rho * inv;
      // Stress extrapolated from the material with the body force (g − a_w), so that the
      // wall carries the weight above it (PHYSICS.md §2 Boundaries; docs/sph.md).
      const double corr = ((gx - awx) * s.rx + (gy - awy) * s.ry) * inv;
      sigma = {s.sxx * inv - corr, s.syy * inv - corr, s.sxy * inv};
      const WallGhost g = wall_rule(wall_rule_, sigma, corr, rel, v, {{bnx_[b], bny_[b]}});
      sigma = g.stress;
      v = g.velocity;
    }
    prepare_boundary(b, rho, sigma, v, {{vwx, vwy}}, avt);
  }
#pragma omp barrier
}

void SphSolver::prepare_boundary(std::size_t b, double rho, const GhostStress& sigma, const Vec2& v,
                                 const Vec2& v_wall, double slip) {
  const std::size_t k = n_ + b;
  pvx_[k] = v[0];
  pvy_[k] = v[1];
  cvx_[k] = v_wall[0];  // continuity sees the wall's own velocity (the viscosity too, unless
  cvy_[k] = v_wall[1];  // only the normal approach is damped: + the material's slip along it)
  avx_[k] = v_wall[0] + slip * (-bny_[b]);
  avy_[k] = v_wall[1] + slip * bnx_[b];
  prho_[k] = rho;
  pvol_[k] = mass_ / rho;
  const double ir2 = 1.0 / (rho * rho);
  mxx_[k] = sigma.xx * ir2;
  myy_[k] = sigma.yy * ir2;
  mxy_[k] = myx_[k] = sigma.xy * ir2;
  const ArtificialStress r =
      artificial_stress(sigma.xx, sigma.yy, sigma.xy, rho, params_.artificial_stress);
  rxx_[k] = r.xx;
  ryy_[k] = r.yy;
  rxy_[k] = r.xy;
  has_r_[k] = r.active();
}

void SphSolver::prepare_particle(std::size_t i, const SphState& u, bool with_stress) {
  const double m = mass_, eps = params_.artificial_stress;
  const bool tl = params_.total_lagrangian;
  // Total-Lagrangian: kernel sums over the initial configuration with the reference density.
  px_[i] = tl ? scene_.position[id_[i]][0] : u.x[i];
  py_[i] = tl ? scene_.position[id_[i]][1] : u.y[i];
  pvx_[i] = cvx_[i] = avx_[i] = u.vx[i];
  pvy_[i] = cvy_[i] = avy_[i] = u.vy[i];
  const double rho = tl ? params_.density : u.rho[i];
  prho_[i] = rho;
  pvol_[i] = m / rho;
  if (!with_stress) return;
  const double ir2 = 1.0 / (rho * rho);
  // A = σ/ρ², or P/ρ0² with the first Piola stress P = J σ F⁻ᵀ = σ cof F (total-Lagrangian).
  double a_xx = u.sxx[i] * ir2, a_xy = u.sxy[i] * ir2, a_yx = a_xy, a_yy = u.syy[i] * ir2;
  if (tl) {
    const VelocityGradient& f = def_grad_[i];
    const double sxx = a_xx, sxy = a_xy, syy = a_yy;
    a_xx = sxx * f.yy - sxy * f.xy;
    a_xy = -sxx * f.yx + sxy * f.xx;
    a_yx = sxy * f.yy - syy * f.xy;
    a_yy = -sxy * f.yx + syy * f.xx;
  }
  // M = A B⁻ᵀ with the renormalisation of the last kinematic pass (identity if off).
  static constexpr VelocityGradient identity{1.0, 0.0, 0.0, 1.0};
  const VelocityGradient& c = params_.momentum_correction ? binv_[i] : identity;
  mxx_[i] = a_xx * c.xx + a_xy * c.xy;
  mxy_[i] = a_xx * c.yx + a_xy * c.yy;
  myx_[i] = a_yx * c.xx + a_yy * c.xy;
  myy_[i] = a_yx * c.yx + a_yy * c.yy;
  const ArtificialStress r = artificial_stress(u.sxx[i], u.syy[i], u.sxy[i], rho, eps);
  rxx_[i] = r.xx;
  ryy_[i] = r.yy;
  rxy_[i] = r.xy;
  has_r_[i] = r.active();
  if (params_.viscosity_switch) {
    // From the velocity gradient of this step's kinematic pass (zero before the first step).
    const VelocityGradient& l = vel_grad_[i];
    visc_switch_[i] = balsara_switch(l.xx, l.xy, l.yx, l.yy, switch_floor_);
  }
}

int SphSolver::kinematic_fields() const {
  return first_diffusion_field(params_.gradient_correction) +
         (params_.stress_diffusion > 0.0 ? kTensorFields : 0);
}

void SphSolver::kinematic_chunk(int c) {
  const bool with_d = params_.stress_diffusion > 0.0;
  if (params_.gradient_correction)
    with_d ? kinematic_chunk_impl<true, true>(c) : kinematic_chunk_impl<true, false>(c);
  else
    with_d ? kinematic_chunk_impl<false, true>(c) : kinematic_chunk_impl<false, false>(c);
}

template <bool kWithB, bool kWithD>
void SphSolver::kinematic_chunk_impl(int c) {
  constexpr int fd = first_diffusion_field(kWithB);
  constexpr int nf = fd + (kWithD ? kTensorFields : 0);
  const std::size_t lo = chunk_begin(c), hi = chunk_begin(c + 1);
  const auto hn = static_cast<std::size_t>(halos_.size());
  const auto h0 = static_cast<std::size_t>(halos_.at[c]);
  const auto hs = static_cast<std::size_t>(halos_.at[c + 1]) - h0;
  // Field f of row j: own[f][j] for j in the chunk, halo[f][j − hi] beyond it.
  double* own[kFields];
  double* halo[kFields];
  for (int f = 0; f < nf; ++f) {
    own[f] = acc_.data() + f * n_;
    halo[f] = halo_.data() + f * hn + h0;
    std::fill(own[f] + lo, own[f] + hi, 0.0);
    std::fill(halo[f], halo[f] + hs, 0.0);
  }
  // Local copies: the stores to the accumulators cannot change them, so they stay in registers.
  const WendlandC2<2> kernel = kernel_;
  const double sup2 = kernel.support * kernel.support;
  const double m = mass_;
  const std::uint32_t* pj = pair_j_.data();
  const double *x = px_.data(), *y = py_.data(), *vx = pvx_.data(), *vy = pvy_.data();
  const double *cx = cvx_.data(), *cy = cvy_.data();
  const double* vol = pvol_.data();
  // Stress diffusion: σⁿ (the state's, which the predictor carries unchanged) and the
  // geostatic difference's constants.
  const double *sxx = u_.sxx.data(), *syy = u_.syy.data(), *szz = u_.szz.data();
  const double* sxy = u_.sxy.data();
  const double rho0 = params_.density, k0 = params_.stress_diffusion_k0;
  const Vec2 grav = params_.gravity;
  for (std::size_t i = lo; i < hi; ++i) {
    // Row i's sums in registers, from what the earlier rows of the chunk added to it.
    double si[kFields];
    for (int f = 0; f < nf; ++f) si[f] = own[f][i];
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      const std::uint32_t j = pj[p];
      const double dx = x[i] - x[j], dy = y[i] - y[j];
      const double r2 = dx * dx + dy * dy;
      if (r2 >= sup2) continue;
      const double f = kernel.gradient_factor(kernel.at(std::sqrt(r2)));
      const Vec2 g{{dx * f, dy * f}};  // ∇_i W_ij (PHYSICS.md §2 Kernel)
      // Continuity, the same for i and j; a wall particle enters with the wall velocity (no
      // spurious compression by the ghost shear).
      const double cr = continuity_term(m, {{cx[i] - cx[j], cy[i] - cy[j]}}, g);
      // Velocity gradient and the renormalisation B (the same form with x for v).
      const Vec2 v_ij{{vx[i] - vx[j], vy[i] - vy[j]}}, x_ij{{dx, dy}};
      const Vec2 gj{{vol[j] * g[0], vol[j] * g[1]}};
      const VelocityGradient li = velocity_gradient_term(v_ij, gj);
      si[0] += cr;
      si[1] += li.xx;
      si[2] += li.xy;
      si[3] += li.yx;
      si[4] += li.yy;
      if constexpr (kWithB) {
        const VelocityGradient bi = velocity_gradient_term(x_ij, gj);
        si[5] += bi.xx;
        si[6] += bi.xy;
        si[7] += bi.yx;
        si[8] += bi.yy;
      }
      if (j >= n_) continue;  // a boundary particle's sums are not used
      PlaneStress diff;
      if constexpr (kWithD) {
        // Material neighbours only: the boundary particles' stress is itself a kernel average.
        diff = stress_diffusion_difference({sxx[i], syy[i], szz[i], sxy[i]},
                                           {sxx[j], syy[j], szz[j], sxy[j]},
                                           -rho0 * (grav[0] * dx + grav[1] * dy), k0);
        const double fj = vol[j] * f;
        si[fd] += diff.xx * fj;
        si[fd + 1] += diff.yy * fj;
        si[fd + 2] += diff.zz * fj;
        si[fd + 3] += diff.xy * fj;
      }
      double* const* dst = own;
      std::size_t k = j;
      if (j >= hi) {
        dst = halo;
        k = j - hi;
      }
      const Vec2 gi{{vol[i] * g[0], vol[i] * g[1]}};
      const VelocityGradient lj = velocity_gradient_term(v_ij, gi);
      dst[0][k] += cr;
      dst[1][k] += lj.xx;
      dst[2][k] += lj.xy;
      dst[3][k] += lj.yx;
      dst[4][k] += lj.yy;
      if constexpr (kWithB) {
        const VelocityGradient bj = velocity_gradient_term(x_ij, gi);
        dst[5][k] += bj.xx;
        dst[6][k] += bj.xy;
        dst[7][k] += bj.yx;
        dst[8][k] += bj.yy;
      }
      if constexpr (kWithD) {
        const double fi = vol[i] * f;
        dst[fd][k] -= diff.xx * fi;
        dst[fd + 1][k] -= diff.yy * fi;
        dst[fd + 2][k] -= diff.zz * fi;
        dst[fd + 3][k] -= diff.xy * fi;
      }
    }
    for (int f = 0; f < nf; ++f) own[f][i] = si[f];
  }
}

void SphSolver::momentum_chunk(int c) {
  const std::size_t lo = chunk_begin(c), hi = chunk_begin(c + 1);
  const auto hn = static_cast<std::size_t>(halos_.size());
  const auto h0 = static_cast<std::size_t>(halos_.at[c]);
  const auto hs = static_cast<std::size_t>(halos_.at[c + 1]) - h0;
  double* own_x = acc_.data();
  double* own_y = acc_.data() + n_;
  double* halo_x = halo_.data() + h0;
  double* halo_y = halo_.data() + hn + h0;
  std::fill(own_x + lo, own_x + hi, 0.0);
  std::fill(own_y + lo, own_y + hi, 0.0);
  std::fill(halo_x, halo_x + hs, 0.0);
  std::fill(halo_y, halo_y + hs, 0.0);
  // Local copies: the stores to the accumulators cannot change them, so they stay in registers.
  const WendlandC2<2> kernel = kernel_;
  const MonaghanViscosity viscosity = viscosity_;
  const double sup2 = kernel.support * kernel.support;
  const double nexp = params_.artificial_stress_exponent, inv_wdp = 1.0 / w_dp_;
  const double m = mass_;
  const std::uint32_t* pj = pair_j_.data();
  const double *x = px_.data(), *y = py_.data(), *vx = avx_.data(), *vy = avy_.data();
  const double* rho = prho_.data();
  const double *mxx = mxx_.data(), *mxy = mxy_.data(), *myx = myx_.data(), *myy = myy_.data();
  const std::uint8_t* hr = has_r_.data();
  const bool switched = params_.viscosity_switch;
  const double* sw = visc_switch_.data();
  for (std::size_t i = lo; i < hi; ++i) {
    double ax = own_x[i], ay = own_y[i];
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      const std::uint32_t j = pj[p];
      const double dx = x[i] - x[j], dy = y[i] - y[j];
      const double r2 = dx * dx + dy * dy;
      if (r2 >= sup2) continue;
      const WendlandC2<2>::Point kp = kernel.at(std::sqrt(r2));
      const double f = kernel.gradient_factor(kp);
      const Vec2 g{{dx * f, dy * f}};
      const double vr = (vx[i] - vx[j]) * dx + (vy[i] - vy[j]) * dy;
      double visc = monaghan_viscosity(viscosity, vr, r2, rho[i], rho[j]);
      // The switch between material particles only: the walls' term already damps only the
      // wall-normal approach by default (prepare_boundary), no shear.
      if (switched && visc != 0.0 && j < n_) visc *= 0.5 * (sw[i] + sw[j]);
      // Momentum (PHYSICS.md §2) with each particle's M = (σ/ρ²) B⁻ᵀ (the renormalised
      // gradient), and the artificial stress where either particle carries one.
      Vec2 fp =
          stress_term({mxx[i], mxy[i], myx[i], myy[i]}, {mxx[j], mxy[j], myx[j], myy[j]}, visc, g);
      if (hr[i] | hr[j]) {
        const double fn = artificial_stress_factor(kernel.value(kp), inv_wdp, nexp);
        fp +=
            artificial_stress_term(fn, {rxx_[i], ryy_[i], rxy_[i]}, {rxx_[j], ryy_[j], rxy_[j]}, g);
      }
      ax += m * fp[0];
      ay += m * fp[1];
      if (j >= n_) continue;  // a boundary particle's acceleration is not used
      if (j < hi) {
        own_x[j] -= m * fp[0];
        own_y[j] -= m * fp[1];
      } else {
        halo_x[j - hi] -= m * fp[0];
        halo_y[j - hi] -= m * fp[1];
      }
    }
    own_x[i] = ax;
    own_y[i] = ay;
  }
}

void SphSolver::add_halos(int c, int fields) {
  const std::int64_t lo = chunk_row_[c], hi = chunk_row_[c + 1];
  const auto hn = static_cast<std::size_t>(halos_.size());
  for (int u = halos_.first_source[c]; u < c; ++u) {
    const std::int64_t base = chunk_row_[u + 1] - halos_.at[u];  // row of halo entry 0
    const std::int64_t end = std::min(hi, halos_.end[u]);
    for (int f = 0; f < fields; ++f) {
      double* own = acc_.data() + f * n_;
      const double* halo = halo_.data() + f * hn;
      for (std::int64_t i = lo; i < end; ++i) own[i] += halo[i - base];
    }
  }
}

void SphSolver::kinematics(const SphState& u, double t) {
  update_boundary_positions(t);
  const int nf = kinematic_fields();
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
    int c0, c1;
    std::tie(c0, c1) = thread_all_chunks(omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t i = chunk_begin(c0); i < chunk_begin(c1); ++i) prepare_particle(i, u, false);
#pragma omp barrier
    boundary_ghosts(u, t);
    for (int c = c0; c < c1; ++c) kinematic_chunk(c);
#pragma omp barrier
    for (int c = c0; c < c1; ++c) {
      add_halos(c, nf);
      for (std::size_t i = chunk_begin(c); i < chunk_begin(c + 1); ++i) reduce_kinematics(i);
    }
  }
}

void SphSolver::reduce_kinematics(std::size_t i) {
  const bool correct = params_.gradient_correction;
  const double min_det = params_.total_lagrangian ? kMinDetReference : kMinDet;
  double s[kFields] = {};
  const int nf = kinematic_fields();
  for (int f = 0; f < nf; ++f) s[f] = acc_[f * n_ + i];
  rate_rho_[i] = s[0];
  if (params_.stress_diffusion > 0.0) {
    // dσ/dt = 2 ζ h c Σ_j V_j (σ_i − σ_j − σ^g_ij)(∂W/∂r)/r (∂W/∂r < 0: towards the neighbours).
    const double* d = s + first_diffusion_field(correct);
    const double k = 2.0 * params_.stress_diffusion * kernel_.h * sound_speed_;
    diffusion_rate_[i] = {k * d[0], k * d[1], k * d[2], k * d[3]};
  }
  VelocityGradient l{s[1], s[2], s[3], s[4]};
  VelocityGradient c{1.0, 0.0, 0.0, 1.0};
  if (correct) {
    // L = L̃ B⁻¹ where B is well conditioned (det B ≈ 1 inside, ≈ 0.5 at a free surface); the
    // raw L̃ (B⁻¹ = I) elsewhere (isolated particles). B⁻¹ is kept for the momentum equation.
    const double det = s[5] * s[8] - s[6] * s[7];
    if (det > min_det) {
      const double id = 1.0 / det;
      c = {s[8] * id, -s[6] * id, -s[7] * id, s[5] * id};
    }
    l = {s[1] * c.xx + s[2] * c.yx, s[1] * c.xy + s[2] * c.yy, s[3] * c.xx + s[4] * c.yx,
         s[3] * c.xy + s[4] * c.yy};
  }
  binv_[i] = c;
  vel_grad_[i] = l;
}

void SphSolver::accelerations(const SphState& u, double t) {
  update_boundary_positions(t);
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
    int c0, c1;
    std::tie(c0, c1) = thread_all_chunks(omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t i = chunk_begin(c0); i < chunk_begin(c1); ++i) prepare_particle(i, u, true);
#pragma omp barrier
    boundary_ghosts(u, t);
    for (int c = c0; c < c1; ++c) momentum_chunk(c);
#pragma omp barrier
    for (int c = c0; c < c1; ++c) {
      add_halos(c, 2);
      for (std::size_t i = chunk_begin(c); i < chunk_begin(c + 1); ++i) reduce_accelerations(i);
    }
  }
}

void SphSolver::reduce_accelerations(std::size_t i) {
  ax_[i] = params_.gravity[0] + acc_[i];
  ay_[i] = params_.gravity[1] + acc_[n_ + i];
}

void SphSolver::step() {
  const double dt = next_time_step(), half = 0.5 * dt;
  by_id_valid_ = false;
  update_boundary_positions(time_);
  maybe_rebuild(dt);
  update_boundary_positions(time_ + half);
  const std::uint8_t* clamped = clamped_.data();
  const int nf = kinematic_fields();
  bool rebuilt = false;
  const std::uint64_t kinematic_pass = ++pass_, momentum_pass = ++pass_;
  // Kick–drift–kick leapfrog (PHYSICS.md §2 Time integration; docs/sph.md): predictor
  // v^{n+½} = vⁿ + Δt/2 aⁿ, x^{n+½} = xⁿ + Δt/2 v^{n+½}; ρ and σ advanced over Δt with the
  // velocity gradient of (x^{n+½}, v^{n+½}); corrector v^{n+1} = v^{n+½} + Δt/2 a^{n+1}.
  // One parallel region per step; each thread runs the particle loops on the rows of its
  // chunks of the pair loops, and each particle loop also does the per-particle work of the
  // next phase; a thread finishes (reduction, particle work) each of its chunks as soon as the
  // chunks that reach its rows are done, instead of waiting at a barrier (docs/sph.md Threads).
  // With ranks (docs/parallel.md SPH), a rank's threads take its chunks; the loops over all
  // particles (predictor, pair inputs, ghosts, filter) run whole on every rank, and the pair
  // sums, reductions and updates on its own rows, whose results the ranks then share.
  const bool shared = ranks_ != nullptr;
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
    const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
    int c0, c1, a0, a1;
    std::tie(c0, c1) = thread_chunks(tid, nth);
    std::tie(a0, a1) = thread_all_chunks(tid, nth);  // c0, c1 without ranks
    for (std::size_t i = chunk_begin(a0); i < chunk_begin(a1); ++i) {
      if (clamped[i]) {
        mid_.vx[i] = mid_.vy[i] = 0.0;
      } else {
        mid_.vx[i] = u_.vx[i] + half * ax_[i];
        mid_.vy[i] = u_.vy[i] + half * ay_[i];
      }
      mid_.x[i] = u_.x[i] + half * mid_.vx[i];
      mid_.y[i] = u_.y[i] + half * mid_.vy[i];
      mid_.rho[i] = u_.rho[i];
      // σ is advanced after this pass: the walls' ghost stress and slide rule see σⁿ.
      mid_.sxx[i] = u_.sxx[i];
      mid_.syy[i] = u_.syy[i];
      mid_.szz[i] = u_.szz[i];
      mid_.sxy[i] = u_.sxy[i];
      prepare_particle(i, mid_, false);
    }
#pragma omp barrier
    boundary_ghosts(mid_, time_ + half);
    // The last chunks first: they are the ones the next thread's rows wait for.
    for (int c = c1 - 1; c >= c0; --c) {
      kinematic_chunk(c);
      mark_done(c, kinematic_pass);
    }
    if (shared && tid == 0) share_halos(kinematic_pass, nf);
    finish_chunks(c0, c1, kinematic_pass, [&](int c) {
      add_halos(c, nf);
      for (std::size_t i = chunk_begin(c); i < chunk_begin(c + 1); ++i) {
        reduce_kinematics(i);
        advance_particle(i, dt);
        if (!shared) prepare_particle(i, u_, true);
      }
    });
#pragma omp barrier
    if (shared) {
      // The other ranks' rows, then every row's pair inputs: before the filter, as the update
      // above prepares them without ranks (the momentum pass sees the ρ before the filter).
#pragma omp master
      share_rows(kAdvancedValues, [&](std::size_t i, auto&& io) { advanced_values(i, io); });
#pragma omp barrier
      for (std::size_t i = chunk_begin(a0); i < chunk_begin(a1); ++i) prepare_particle(i, u_, true);
#pragma omp barrier
    }
#pragma omp master
    {
      time_ += dt;
      ++step_;
      last_dt_ = dt;
      update_boundary_positions(time_);
      if (params_.density_filter_interval > 0 && step_ % params_.density_filter_interval == 0)
        filter_density();
      if (gate_present_ && time_ >= params_.gate_removal_time) {
        gate_present_ = false;
        rebuild_pairs();  // reorders: the pair inputs are prepared again below
        rebuilt = true;
      }
    }
#pragma omp barrier
    if (rebuilt) {
      std::tie(c0, c1) = thread_chunks(tid, nth);
      std::tie(a0, a1) = thread_all_chunks(tid, nth);
      for (std::size_t i = chunk_begin(a0); i < chunk_begin(a1); ++i) prepare_particle(i, u_, true);
#pragma omp barrier
    }
    boundary_ghosts(u_, time_);
    for (int c = c1 - 1; c >= c0; --c) {
      momentum_chunk(c);
      mark_done(c, momentum_pass);
    }
    if (shared && tid == 0) share_halos(momentum_pass, 2);
    RowExtrema e;  // of this thread's rows, for the next step's Δt and list-build test
    finish_chunks(c0, c1, momentum_pass, [&](int c) {
      add_halos(c, 2);
      for (std::size_t i = chunk_begin(c); i < chunk_begin(c + 1); ++i) {
        reduce_accelerations(i);
        if (!clamped[i]) {
          u_.vx[i] += half * ax_[i];
          u_.vy[i] += half * ay_[i];
        }
        add_row_extrema(i, e);
      }
    });
    static_cast<RowExtrema&>(extrema_[tid]) = e;
#pragma omp master
    extrema_threads_ = nth;
  }
  // With ranks a thread's rows are not all the rows: the next step takes the loop.
  extrema_step_ = shared ? kNoExtrema : step_;
  if (shared) share_rows(kKickedValues, [&](std::size_t i, auto&& io) { kicked_values(i, io); });
}

void SphSolver::filter_density() {
  // Colagrossi & Landrini (2003): the Shepard-normalised kernel average of the density. Pair
  // continuity gives ρ_i = ρ_i(0) + m Σ_j [W_ij(t) − W_ij(0)] (d/dt W_ij = v_ij·∇_iW_ij), so a
  // particle that moves from the interior to a free surface loses the kernel sum of the
  // missing neighbours (up to ≈ ρ0/2) without any dilation of the material; the normalised
  // average is exact for a uniform density at a free surface too.
  filter_num_.resize(n_);
  filter_den_.resize(n_);
  const double w0 = kernel_.value(0.0);
  for (std::size_t i = 0; i < n_; ++i) {
    filter_num_[i] = w0;  // m cancels: equal masses
    filter_den_[i] = w0 / u_.rho[i];
  }
  for (std::size_t i = 0; i < n_; ++i)
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      const std::uint32_t j = pair_j_[p];
      if (j >= n_) continue;
      const double dx = u_.x[i] - u_.x[j], dy = u_.y[i] - u_.y[j];
      const double w = kernel_.value(std::sqrt(dx * dx + dy * dy));
      if (w == 0.0) continue;
      filter_num_[i] += w;
      filter_num_[j] += w;
      filter_den_[i] += w / u_.rho[j];
      filter_den_[j] += w / u_.rho[i];
    }
  for (std::size_t i = 0; i < n_; ++i) u_.rho[i] = filter_num_[i] / filter_den_[i];
}

void SphSolver::advance_particle(std::size_t i, double dt) {
  const double half = 0.5 * dt;
  const DruckerPrager& mat = params_.material;
  const bool closure = params_.crack_closure, tl = params_.total_lagrangian;
  const double max_dil = params_.max_dilation, rho0 = params_.density;
  u_.x[i] += dt * mid_.vx[i];
  u_.y[i] += dt * mid_.vy[i];
  u_.vx[i] = mid_.vx[i];
  u_.vy[i] = mid_.vy[i];
  if (tl) {
    // The kinematic pass gave Ḟ; the spatial velocity gradient is L = Ḟ F⁻¹ at the midpoint
    // F^{n+½}, and ρ = ρ0/det F.
    VelocityGradient& f = def_grad_[i];
    const VelocityGradient fd = vel_grad_[i];
    const double mxx = f.xx + half * fd.xx, mxy = f.xy + half * fd.xy;
    const double myx = f.yx + half * fd.yx, myy = f.yy + half * fd.yy;
    const double inv = 1.0 / (mxx * myy - mxy * myx);
    vel_grad_[i] = {(fd.xx * myy - fd.xy * myx) * inv, (-fd.xx * mxy + fd.xy * mxx) * inv,
                    (fd.yx * myy - fd.yy * myx) * inv, (-fd.yx * mxy + fd.yy * mxx) * inv};
    f = {f.xx + dt * fd.xx, f.xy + dt * fd.xy, f.yx + dt * fd.yx, f.yy + dt * fd.yy};
    u_.rho[i] = rho0 / (f.xx * f.yy - f.xy * f.yx);
    contact_rho_[i] = u_.rho[i];
  } else {
    u_.rho[i] += dt * rate_rho_[i];
    contact_rho_[i] += dt * rate_rho_[i];
  }
  // Stress over Δt at the fixed velocity gradient, midpoint in σ (Jaumann and plastic terms
  // depend on σ), then the return (PHYSICS.md §2 Stress return).
  VelocityGradient l = vel_grad_[i];
  // Crack closure: compression first closes the open cracks, stress-free (docs/sph.md).
  if (closure) opening_[i] -= close_cracks(l, opening_[i], dt);
  // Dilatancy cut-off (docs/sph.md): ψ fades linearly to 0 as the dilation ρ0/ρ − 1 reaches
  // max_dilation, the critical state (Been & Jefferies 1985 state parameter).
  DruckerPrager mat_i = mat;
  if (max_dil > 0.0 && u_.rho[i] < rho0)
    mat_i.alpha_psi *= dilatancy_scale(rho0 / u_.rho[i] - 1.0, max_dil);
  const PlaneStress s0{u_.sxx[i], u_.syy[i], u_.szz[i], u_.sxy[i]};
  const PlaneStress& d = diffusion_rate_[i];  // zero without stress diffusion
  const StressRateResult r0 = stress_rate(mat_i, s0, l);
  PlaneStress sh{s0.xx + half * (r0.rate.xx + d.xx), s0.yy + half * (r0.rate.yy + d.yy),
                 s0.zz + half * (r0.rate.zz + d.zz), s0.xy + half * (r0.rate.xy + d.xy)};
  const StressRateResult r1 = stress_rate(mat_i, sh, l);
  PlaneStress s1{s0.xx + dt * (r1.rate.xx + d.xx), s0.yy + dt * (r1.rate.yy + d.yy),
                 s0.zz + dt * (r1.rate.zz + d.zz), s0.xy + dt * (r1.rate.xy + d.xy)};
  const ReturnResult ret = return_to_yield(mat, s1);
  u_.sxx[i] = s1.xx;
  u_.syy[i] = s1.yy;
  u_.szz[i] = s1.zz;
  u_.sxy[i] = s1.xy;
  eps_p_[i] += dt * r1.plastic_strain_rate + ret.plastic_strain;
  if (closure && (ret.opening > 0.0 || opening_[i] > 0.0)) {
    // Open cracks need room: no more opening than the dilation ρ0/ρ − 1 below the packed
    // density (a particle compressed to ρ0 by its neighbours is in contact, whatever its
    // history).
    const double room = std::max(0.0, rho0 / contact_rho_[i] - 1.0);
    opening_[i] = std::min(opening_[i] + ret.opening, room);
  }
  yielding_[i] = r1.lambda_dot > 0.0 || ret.scaled || ret.cracked;
}

double SphSolver::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < n_; ++i) e += u_.vx[i] * u_.vx[i] + u_.vy[i] * u_.vy[i];
  return 0.5 * mass_ * e;
}

double SphSolver::max_speed() const {
  return std::sqrt(row_extrema().v2);
}

double SphSolver::max_density_deviation() const {
  double d = 0.0;
  for (std::size_t i = 0; i < n_; ++i) d = std::max(d, std::abs(u_.rho[i] / params_.density - 1.0));
  return d;
}

double SphSolver::yielding_fraction() const {
  if (n_ == 0) return 0.0;
  std::size_t c = 0;
  for (auto y : yielding_) c += y;
  return static_cast<double>(c) / static_cast<double>(n_);
}

Vec2 SphSolver::total_momentum() const {
  Vec2 p{};
  for (std::size_t i = 0; i < n_; ++i) {
    p[0] += mass_ * u_.vx[i];
    p[1] += mass_ * u_.vy[i];
  }
  return p;
}

std::optional<std::string> SphSolver::health_problem() const {
  const auto where = [&](std::size_t i) {
    return fmt::format("step {}, t = {:.6g} s, particle {} at ({:.6g}, {:.6g})", step_, time_,
                       id_[i], u_.x[i], u_.y[i]);
  };
  for (std::size_t i = 0; i < n_; ++i) {
    const double vals[] = {u_.x[i],   u_.y[i],   u_.vx[i],  u_.vy[i], u_.rho[i],
                           u_.sxx[i], u_.syy[i], u_.szz[i], u_.sxy[i]};
    const char* names[] = {"x", "y", "vx", "vy", "density", "sxx", "syy", "szz", "sxy"};
    for (int k = 0; k < 9; ++k)
      if (!std::isfinite(vals[k]))
        return fmt::format("SPH: non-finite {} = {} at {}", names[k], vals[k], where(i));
    const double dev = u_.rho[i] / params_.density - 1.0;
    // Compression beyond the limit is a blow-up; expansion is allowed further, since a
    // granular particle that leaves its neighbours (front, splash) dilutes without stress.
    if (dev > params_.max_density_deviation || dev < -params_.max_density_expansion)
      return fmt::format(
          "SPH: density {:.6g} kg/m^3 deviates {:.1f} % from the reference {:.6g} "
          "(limits +{:.0f} %, -{:.0f} %) at {}",
          u_.rho[i], 100.0 * dev, params_.density, 100.0 * params_.max_density_deviation,
          100.0 * params_.max_density_expansion, where(i));
    if (u_.x[i] < scene_.domain_lo[0] || u_.y[i] < scene_.domain_lo[1] ||
        u_.x[i] > scene_.domain_hi[0] || u_.y[i] > scene_.domain_hi[1])
      return fmt::format("SPH: particle left the domain [{:.4g}, {:.4g}] x [{:.4g}, {:.4g}] at {}",
                         scene_.domain_lo[0], scene_.domain_hi[0], scene_.domain_lo[1],
                         scene_.domain_hi[1], where(i));
  }
  return std::nullopt;
}

void SphSolver::save_state(BinaryWriter& out) const {
  out.tag("sph-solver-v4");
  out.put<std::uint64_t>(n_);
  out.put<std::uint64_t>(nb_);
  out.put(time_);
  out.put(step_);
  out.put(last_dt_);
  out.put<std::uint8_t>(gate_present_);
  // By particle id: the solver's order follows from the reference positions (reorder).
  for (const auto* v : {&u_.x, &u_.y, &u_.vx, &u_.vy, &u_.rho, &u_.sxx, &u_.syy, &u_.szz, &u_.sxy,
                        &eps_p_, &opening_, &contact_rho_, &x_build_, &y_build_})
    out.put(in_id_order(*v));
  out.put(in_id_order(yielding_));
  out.put(in_id_order(binv_));
  out.put(in_id_order(def_grad_));
  out.put(in_id_order(ax_));
  out.put(in_id_order(ay_));
  out.put(rebuilds_);
}

template <class T>
std::vector<T> SphSolver::in_id_order(const std::vector<T>& v) const {
  std::vector<T> out(v);  // a longer array (x_build_: boundary after material) keeps its tail
  for (std::size_t s = 0; s < n_; ++s) out[id_[s]] = v[s];
  return out;
}

const SphSolver::ByIdView& SphSolver::by_id() const {
  if (by_id_valid_) return by_id_;
  ByIdView& b = by_id_;
  b.u.resize(n_);
  b.eps_p.resize(n_);
  b.opening.resize(n_);
  b.yielding.resize(n_);
  b.vel_grad.resize(n_);
  b.def_grad.resize(n_);
  for (std::size_t s = 0; s < n_; ++s) {
    const std::size_t k = id_[s];
    b.u.x[k] = u_.x[s];
    b.u.y[k] = u_.y[s];
    b.u.vx[k] = u_.vx[s];
    b.u.vy[k] = u_.vy[s];
    b.u.rho[k] = u_.rho[s];
    b.u.sxx[k] = u_.sxx[s];
    b.u.syy[k] = u_.syy[s];
    b.u.szz[k] = u_.szz[s];
    b.u.sxy[k] = u_.sxy[s];
    b.eps_p[k] = eps_p_[s];
    b.opening[k] = opening_[s];
    b.yielding[k] = yielding_[s];
    b.vel_grad[k] = vel_grad_[s];
    b.def_grad[k] = def_grad_[s];
  }
  by_id_valid_ = true;
  return b;
}

void SphSolver::load_state(BinaryReader& in) {
  extrema_step_ = kNoExtrema;
  in.expect_tag("sph-solver-v4");
  const auto n = in.get<std::uint64_t>(), nb = in.get<std::uint64_t>();
  if (n != n_ || nb != nb_)
    throw RunError(
        fmt::format("SPH checkpoint has {} particles and {} boundary particles; this "
                    "case has {} and {}",
                    n, nb, n_, nb_));
  in.get(time_);
  in.get(step_);
  in.get(last_dt_);
  gate_present_ = in.get<std::uint8_t>() != 0;
  for (auto* v : {&u_.x, &u_.y, &u_.vx, &u_.vy, &u_.rho, &u_.sxx, &u_.syy, &u_.szz, &u_.sxy,
                  &eps_p_, &opening_, &contact_rho_, &x_build_, &y_build_}) {
    in.get(*v);
    if (v->size() != (v == &x_build_ || v == &y_build_ ? nt_ : n_))
      throw RunError("SPH checkpoint is damaged: an array has the wrong length");
  }
  in.get(yielding_);
  if (yielding_.size() != n_) throw RunError("SPH checkpoint is damaged: yielding flags");
  in.get(binv_);
  if (binv_.size() != n_) throw RunError("SPH checkpoint is damaged: renormalisation");
  in.get(def_grad_);
  if (def_grad_.size() != n_) throw RunError("SPH checkpoint is damaged: deformation gradient");
  in.get(ax_);
  in.get(ay_);
  if (ax_.size() != n_ || ay_.size() != n_) throw RunError("SPH checkpoint is damaged: a");
  in.get(rebuilds_);
  // The arrays are by id; the order and the pair list follow from the saved reference
  // positions as in the run that wrote them: identical order, list and sums.
  for (std::size_t i = 0; i < n_; ++i) id_[i] = static_cast<std::uint32_t>(i);
  clamped_ = scene_.clamped;
  by_id_valid_ = false;
  update_boundary_positions(time_);
  const std::int64_t rebuilds = rebuilds_;
  reorder();
  build_from_reference();
  rebuilds_ = rebuilds;
}

}  // namespace granflow::sph

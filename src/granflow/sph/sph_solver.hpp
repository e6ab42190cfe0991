#pragma once
// The 2D plane-strain elasto-plastic SPH solver (Bui et al. 2008; PHYSICS.md §2): structure of
// arrays, a half pair list with a skin rebuilt from a CellGrid, and kick–drift–kick leapfrog
// (predictor–corrector) time stepping on x, v, ρ, σ. The particles are stored in layers across
// the longest axis, reordered at each list rebuild; the pair loops run by chunks of rows with
// halos (core/chunk_halos.hpp), summed in chunk order: the same bits on any number of threads,
// and on any number of ranks sharing the chunks (RankExchange).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "granflow/core/binary_io.hpp"
#include "granflow/core/chunk_halos.hpp"
#include "granflow/core/vec.hpp"
#include "granflow/neighbor/cell_grid.hpp"
#include "granflow/sph/artificial_viscosity.hpp"
#include "granflow/sph/drucker_prager.hpp"
#include "granflow/sph/sph_params.hpp"
#include "granflow/sph/sph_scene.hpp"
#include "granflow/sph/wall_rule.hpp"
#include "granflow/sph/wendland_kernel.hpp"

namespace granflow::sph {

/// Material state in structure-of-arrays layout.
struct SphState {
  std::vector<double> x, y, vx, vy, rho, sxx, syy, szz, sxy;
  void resize(std::size_t n);
  std::size_t size() const { return x.size(); }
};

/// The ranks of a distributed run as the solver sees them (parallel/distributed_sph.hpp gives it
/// with MPI). Every rank holds the whole state; each computes the pair sums and the particle
/// update of its own contiguous run of chunks, and `share` brings in what the others computed,
/// so that every row's sums are added in the chunk order of a plain run.
class RankExchange {
 public:
  virtual ~RankExchange() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  /// Block r of `buffer` is [offsets[r], offsets[r + 1]) (ranks() + 1 offsets, the same on
  /// every rank); this rank's block is filled. On return every rank's block is. Every rank
  /// calls it at the same point, from the thread that started the process.
  virtual void share(std::vector<double>& buffer, const std::vector<std::int64_t>& offsets) = 0;
};

class SphSolver {
 public:
  SphSolver(SphScene scene, const SphParams& params);

  /// Advances one time step Δt = cfl h/(c + |v|max) (PHYSICS.md §2 Time integration).
  void step();

  std::size_t size() const { return n_; }
  std::size_t boundary_count() const { return nb_; }
  double time() const { return time_; }
  std::int64_t step_index() const { return step_; }
  /// The Δt the next step will use.
  double next_time_step() const;
  /// The Δt of the last step taken (the next one before the first step).
  double last_time_step() const { return last_dt_ > 0.0 ? last_dt_ : next_time_step(); }

  double smoothing_length() const { return kernel_.h; }
  double sound_speed() const { return sound_speed_; }
  double particle_mass() const { return mass_; }
  const SphParams& params() const { return params_; }
  const SphScene& scene() const { return scene_; }
  const WendlandC2<2>& kernel() const { return kernel_; }
  bool gate_present() const { return gate_present_; }
  /// Drum rotation angle θ(t) and rate Ω(t) (linear spin-up over spin_up_time).
  double drum_angle(double t) const;
  double drum_rate(double t) const;

  // Per-particle values by particle id (the scene's order), whatever the solver's own order;
  // gathered on the first call after a step (not while another thread steps the solver).
  const SphState& state() const { return by_id().u; }
  const std::vector<double>& plastic_strain() const { return by_id().eps_p; }
  /// Open crack volumetric strain of each particle (0 unless it cracked and has not closed).
  const std::vector<double>& opening() const { return by_id().opening; }
  const std::vector<std::uint8_t>& yielding() const { return by_id().yielding; }
  /// The velocity gradient of the last step (at x^{n+½}, v^{n+½}).
  const std::vector<VelocityGradient>& velocity_gradient() const { return by_id().vel_grad; }
  /// Deformation gradient of each particle (total-Lagrangian formulation; identity otherwise).
  const std::vector<VelocityGradient>& deformation_gradient() const { return by_id().def_grad; }
  /// Current boundary particle positions (rotated for the drum) and whether each is active.
  Vec2 boundary_position(std::size_t b) const;
  bool boundary_active(std::size_t b) const;

  double kinetic_energy() const;  // per unit depth [J/m]
  double max_speed() const;
  double max_density_deviation() const;  // max |ρ/ρ0 − 1|
  double yielding_fraction() const;
  Vec2 total_momentum() const;
  std::size_t pair_count() const { return pair_j_.size(); }
  std::int64_t rebuild_count() const { return rebuilds_; }

  std::optional<std::string> health_problem() const;

  /// Shares the steps' pair loops and particle updates over the ranks of `exchange` (null, or
  /// one rank: this process computes everything). Every rank must hold the same state (the
  /// same case or checkpoint) and step in lockstep; the state stays the same on every rank.
  void share_over_ranks(RankExchange* exchange);
  /// The rows (solver slots) whose pair sums and update this rank computes: all without ranks.
  std::pair<std::size_t, std::size_t> own_rows() const;

  void save_state(BinaryWriter& out) const;
  void load_state(BinaryReader& in);

 private:
  /// The per-particle outputs in id order (the accessors' view).
  struct ByIdView {
    SphState u;
    std::vector<double> eps_p, opening;
    std::vector<std::uint8_t> yielding;
    std::vector<VelocityGradient> vel_grad, def_grad;
  };
  const ByIdView& by_id() const;
  /// Slot values in id order.
  template <class T>
  std::vector<T> in_id_order(const std::vector<T>& v) const;

  void rebuild_pairs();  // takes the current positions as the reference, reorders, builds
  /// Stores the particles in layers across the longest axis of their reference positions, by
  /// id within a cell: a function of the reference positions only, so that a restart finds the
  /// order of the run it continues.
  void reorder();
  void build_from_reference();  // builds the pair list and its chunks from x_build_, y_build_
  void update_chunks();
  void maybe_rebuild(double dt);
  /// Part `part` of `parts` of the chunks [lo, hi): contiguous, about equal in cost.
  std::pair<int, int> split_chunks(int lo, int hi, int part, int parts) const;
  /// The chunks [first, last) of thread `tid` of `threads` in the pair loops: its share of this
  /// rank's chunks.
  std::pair<int, int> thread_chunks(int tid, int threads) const;
  /// Its share of all chunks, for the loops every rank runs whole (thread_chunks without ranks).
  std::pair<int, int> thread_all_chunks(int tid, int threads) const;
  /// The ranks' runs of chunks (rank_chunk_), after a list build or a change of ranks.
  void assign_rank_chunks();
  /// Waits until chunk u is done in pass `pass`.
  void wait_done(int u, std::uint64_t pass);
  /// With ranks, on the process's first thread once this rank's chunks of pass `pass` are
  /// computed: brings in the other ranks' halos that reach later ranks' rows (the first
  /// `fields` accumulators) and marks their chunks done.
  void share_halos(std::uint64_t pass, int fields);
  /// With ranks: every rank's rows of `values` (k per row; values(i, io) calls io(double&) on
  /// each of row i's k values, in a fixed order) from the rank that computed them.
  template <class Values>
  void share_rows(int k, Values&& values);
  /// What the kinematic pass and the update change in row i (share_rows).
  template <class Io>
  void advanced_values(std::size_t i, Io&& io);
  /// What the momentum pass changes in row i (share_rows).
  template <class Io>
  void kicked_values(std::size_t i, Io&& io);
  std::size_t chunk_begin(int c) const { return static_cast<std::size_t>(chunk_row_[c]); }
  /// The pair-loop inputs of material particle i (positions, velocities, ρ, and with_stress:
  /// M = (σ/ρ²) B⁻ᵀ and the artificial stress).
  void prepare_particle(std::size_t i, const SphState& u, bool with_stress);
  /// The kinematic sums of particle i (halos added) into ρ̇, L and B⁻¹.
  void reduce_kinematics(std::size_t i);
  /// The momentum sums of particle i (halos added) into a (with gravity).
  void reduce_accelerations(std::size_t i);
  /// x, v, ρ (or F) and σ of particle i over Δt from the midpoint kinematics, then the return.
  void advance_particle(std::size_t i, double dt);
  /// Kernel-weighted sums over the material neighbours of a boundary particle: Σ W and the
  /// Shepard numerators Σ W f of σ, ρ and v, and Σ W ρ (x_b − x_i) for the body-force
  /// extrapolation of the stress.
  struct GhostSums {
    double w = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0, rho = 0.0, vx = 0.0, vy = 0.0, rx = 0.0,
           ry = 0.0;
  };
  GhostSums ghost_sums(std::size_t b, const SphState& u) const;
  /// The boundary particles' values from the material at state u (Shepard averages, the
  /// body-force extrapolation, the wall rule); inside a parallel region.
  void boundary_ghosts(const SphState& u, double t);  // the listed ones
  /// The pair-loop inputs of boundary particle b: density, ghost stress, ghost velocity (in the
  /// velocity gradient), wall velocity (continuity, viscosity) and the material's slip along the
  /// wall (viscosity on the normal approach only).
  void prepare_boundary(std::size_t b, double rho, const GhostStress& sigma, const Vec2& v,
                        const Vec2& v_wall, double slip);
  /// The pairs of chunk c's rows: the rates on its rows, its reactions on later ones in its halo.
  void kinematic_chunk(int c);
  template <bool kWithB, bool kWithD>
  void kinematic_chunk_impl(int c);
  /// Accumulators of the kinematic pass: ρ̇ and L, B with the renormalisation, the stress
  /// diffusion's sums with it.
  int kinematic_fields() const;
  void momentum_chunk(int c);
  /// Adds to chunk c's rows the halos of the earlier chunks that reach them, in chunk order
  /// (the first `fields` accumulators).
  void add_halos(int c, int fields);
  /// Chunk c of pass `pass` is computed (its rows' own sums and its halo written).
  void mark_done(int c, std::uint64_t pass);
  /// Calls finish(c) for this thread's chunks [c0, c1) of pass `pass`, each once every chunk
  /// that reaches its rows is done.
  template <class Finish>
  void finish_chunks(int c0, int c1, std::uint64_t pass, Finish&& finish);
  /// Continuity rate, velocity gradient and B⁻¹ at state u (positions, velocities).
  void kinematics(const SphState& u, double t);
  /// Accelerations a = momentum equation + g at state u (positions, velocities, ρ, σ).
  void accelerations(const SphState& u, double t);
  void update_boundary_positions(double t);
  /// The Shepard filter of the density (SphParams::density_filter_interval).
  void filter_density();

  SphScene scene_;
  SphParams params_;
  WendlandC2<2> kernel_;
  MonaghanViscosity viscosity_;
  WallRule wall_rule_;
  std::size_t n_ = 0, nb_ = 0, nt_ = 0;
  double mass_ = 0.0, sound_speed_ = 0.0, w_dp_ = 1.0, skin_ = 0.0, cutoff_ = 0.0;
  int threads_ = 1;
  bool has_rotating_ = false, boundaries_placed_ = false;

  // State, per particle by slot (the solver's order; id_ maps a slot to its particle).
  double time_ = 0.0;
  std::int64_t step_ = 0;
  double last_dt_ = 0.0;
  bool gate_present_ = true;
  SphState u_, mid_;
  std::vector<double> eps_p_;
  std::vector<double> opening_;  // open crack volumetric strain (crack closure), ≥ 0
  // ρ of the plain pair continuity, never filtered: the particle's own kernel sum, i.e. its
  // contact with its neighbours, which bounds the crack opening (docs/sph.md Density).
  std::vector<double> contact_rho_;
  std::vector<std::uint8_t> yielding_;
  std::vector<double> x_build_, y_build_;  // positions at the last pair-list build (material
                                           // then boundary)
  std::vector<std::uint32_t> id_;          // slot → particle id (the scene's index)
  std::vector<std::uint8_t> clamped_;      // by slot
  std::int64_t rebuilds_ = 0;

  // Pair list (half list: material–material with i < j, and material–boundary) by rows:
  // row i's partners are pair_j_[row_start_[i] … row_start_[i + 1]).
  CellGrid<2> grid_;
  std::vector<Vec2> grid_points_;
  std::vector<std::uint32_t> grid_index_;  // grid point -> combined index
  std::vector<std::uint32_t> row_start_, pair_j_;
  std::vector<std::uint32_t> bstart_, bitems_;  // boundary -> material neighbours (CSR)
  std::vector<std::uint32_t> cursor_;
  std::vector<std::uint32_t> ghost_list_;  // boundary particles in a pair (listed neighbours)
  /// Boundary particle b's first material neighbour (bitems_ lists them by increasing row):
  /// ghost_list_ is sorted by it, and a thread takes the ghosts of its own rows.
  std::uint32_t first_neighbour(std::uint32_t b) const { return bitems_[bstart_[b]]; }
  // The largest |x − x_build|² and |v|² over rows, for the Δt and the list-build test.
  struct RowExtrema {
    double d2 = 0.0, v2 = 0.0;
  };
  void add_row_extrema(std::size_t i, RowExtrema& e) const {
    const double dx = u_.x[i] - x_build_[i], dy = u_.y[i] - y_build_[i];
    e.d2 = std::max(e.d2, dx * dx + dy * dy);
    e.v2 = std::max(e.v2, u_.vx[i] * u_.vx[i] + u_.vy[i] * u_.vy[i]);
  }
  RowExtrema row_extrema() const;
  // Each thread's extrema of its rows at the end of step extrema_step_ (valid without ranks),
  // a cache line each.
  struct alignas(64) PaddedExtrema : RowExtrema {};
  std::vector<PaddedExtrema> extrema_;
  int extrema_threads_ = 0;
  static constexpr std::int64_t kNoExtrema = -1;  // extrema_step_ when they hold for no step
  std::int64_t extrema_step_ = kNoExtrema;
  // Chunks of rows (a function of the list, not of the threads): chunk c is rows
  // [chunk_row_[c], chunk_row_[c + 1]); its reactions on later rows go to its halo. A thread
  // takes a contiguous run of chunks (thread_chunks, by chunk_cost_, the running cost) and the
  // same rows in the particle loops.
  std::vector<std::int64_t> chunk_row_, chunk_reach_;
  std::vector<double> chunk_cost_;
  ChunkHalos halos_;
  std::vector<std::uint64_t> chunk_done_;  // the last pass each chunk finished
  std::uint64_t pass_ = 0;                 // pair passes started
  // Ranks sharing the chunks (null: none): rank r computes chunks [rank_chunk_[r],
  // rank_chunk_[r + 1]), contiguous and about equal in cost; its threads split them.
  RankExchange* ranks_ = nullptr;
  std::vector<int> rank_chunk_;
  std::vector<double> share_buffer_;
  std::vector<std::int64_t> share_offsets_;
  // Reordering.
  CellGrid<2> order_grid_;
  std::vector<Vec2> order_points_;
  std::vector<std::uint32_t> order_, perm_, slot_of_;
  std::vector<double> scratch_d_;
  std::vector<std::uint8_t> scratch_u8_;
  std::vector<VelocityGradient> scratch_t_;
  mutable ByIdView by_id_;
  mutable bool by_id_valid_ = false;

  // Combined per-particle inputs of the pair loop (material 0..n−1, boundary n..nt−1).
  // m = (σ/ρ²) B⁻ᵀ (4 components), r = artificial stress.
  // pv: velocity in the velocity gradient (ghost velocity for walls); cv: in continuity and
  // artificial viscosity (the wall's own velocity).
  std::vector<double> px_, py_, pvx_, pvy_, cvx_, cvy_, avx_, avy_, prho_, pvol_, mxx_, mxy_, myx_,
      myy_, rxx_, ryy_, rxy_;
  std::vector<std::uint8_t> has_r_;
  std::vector<double> visc_switch_;  // Balsara's f of each material particle (viscosity_switch)
  double switch_floor_ = 0.0;        // its floor, balsara_floor(c, h)
  std::vector<double> bnx_, bny_;    // current boundary normals
  // Accumulators of the pair loops, 9 fields × n (kinematic pass: drho, L, B; momentum: ax,
  // ay), and of the halos, 9 fields × halos_.size().
  std::vector<double> acc_, halo_;
  // Rates of the material.
  std::vector<double> rate_rho_;
  std::vector<PlaneStress> diffusion_rate_;      // stress diffusion's dσ/dt of the kinematic pass
  std::vector<double> filter_num_, filter_den_;  // Shepard filter sums
  std::vector<double> ax_, ay_;                  // aⁿ for the first kick (part of the state)
  std::vector<VelocityGradient> vel_grad_;
  std::vector<VelocityGradient> binv_;      // B⁻¹ of the last evaluation (part of the state)
  std::vector<VelocityGradient> def_grad_;  // F (total-Lagrangian; part of the state)
};

}  // namespace granflow::sph

#include "granflow/core/error.hpp"
#include "granflow/parallel/distribute.hpp"
#include "granflow/parallel/mpi_session.hpp"

#if !GRANFLOW_HAS_MPI
namespace granflow::parallel {
std::unique_ptr<Simulation> distribute_simulation(std::unique_ptr<Simulation> sim,
                                                  const std::string& bricks, bool) {
  if (!bricks.empty())
    throw InputError("--bricks " + bricks + ": this granflow is built without MPI");
  return sim;
}
void share_packing_by_bricks(PackingShare&) {}
}  // namespace granflow::parallel
#else
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <numeric>
#include <type_traits>

#include "granflow/core/error.hpp"
#include "granflow/io/vtk.hpp"
#include "granflow/parallel/distributed_dem.hpp"
#include "granflow/parallel/distributed_sph.hpp"
#include "granflow/parallel/gather_to_root.hpp"
#include "granflow/parallel/id_order.hpp"
#include "granflow/parallel/packing_bricks.hpp"
#include "granflow/parallel/particle_records.hpp"
#include "granflow/parallel/whole_state.hpp"

namespace granflow::parallel {

namespace {

/// The order that sorts `ids`.
template <class T>
std::vector<std::size_t> order_by(const std::vector<T>& ids) {
  std::vector<std::size_t> o(ids.size());
  std::iota(o.begin(), o.end(), 0);
  std::sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  return o;
}

/// values (`width` per particle) in the order o.
template <class T>
std::vector<T> permuted(const std::vector<T>& v, const std::vector<std::size_t>& o,
                        std::size_t width) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < o.size(); ++k)
    std::copy_n(v.begin() + o[k] * width, width, out.begin() + k * width);
  return out;
}

}  // namespace

template <int D>
DistributedDemSimulation<D>::DistributedDemSimulation(std::unique_ptr<dem::DemSimulation<D>> inner,
                                                      MPI_Comm comm, const std::array<int, D>& dims,
                                                      bool balance)
    : inner_(std::move(inner)),
      domain_(std::make_unique<DemDomain<D>>(comm, inner_->system(), dims,
                                             balance ? nullptr : &inner_->limits())),
      setup_particles_(inner_->system().particles().size()),
      ranks_(domain_->comm()),
      reading_(domain_->comm()) {
  domain_->distribute(inner_->system());
  inner_->system().set_domain_link(domain_.get());
}

template <int D>
DistributedDemSimulation<D>::DistributedDemSimulation(std::unique_ptr<dem::DemSimulation<D>> inner,
                                                      MPI_Comm comm, const std::array<int, D>& dims,
                                                      bool balance, dem::StateOnDisk<D>&& whole)
    : inner_(std::move(inner)) {
  dem::DemSystem<D>& s = inner_->system();
  const ParticleSweep<D> sweep = [&whole](const std::function<void(const Vec<D>&, double)>& f) {
    whole.sweep(f);
  };
  domain_ =
      std::make_unique<DemDomain<D>>(comm, s, sweep, dims, balance ? nullptr : &inner_->limits());
  ranks_ = MpiReduction(domain_->comm());
  reading_ = LockstepReading(domain_->comm());
  const std::uint64_t total = whole.count;
  // The set-up's cuts are made: each rank keeps what its brick owns, as a restart does.
  dem::Particles<D> p;
  std::vector<dem::ContactHistory<D>> walls;
  dem::PairHistories<D> pairs;
  const dem::ShareChoice<D> choice{nullptr, [&](const Vec<D>& x) { return domain_->owns(x); }};
  whole.read([&](BinaryReader& in) { s.load_state_share(in, choice, p, walls, pairs); });
  setup_particles_ = p.size();
  domain_->adopt_share(s, std::move(p), std::move(walls), std::move(pairs));
  // Every rank read the same file: the shares add up to it (else the cache changed between
  // the ranks' reads).
  if (domain_->stats().total != total)
    throw CollectiveRunError(fmt::format(
        "the ranks' shares of the packing cache hold {} particles, the cache {}: the cache file "
        "changed during the set-up; run again",
        domain_->stats().total, total));
  s.shrink_memory();  // as distribute leaves it
  s.set_domain_link(domain_.get());
}

template <int D>
DistributedDemSimulation<D>::~DistributedDemSimulation() {
  inner_->system().set_domain_link(nullptr);
}

template <int D>
ParticleFrame DistributedDemSimulation<D>::particles() const {
  // Field by field, so that rank 0 holds one gathered array beside the frame at a time; the
  // other ranks send theirs and keep an empty frame (frame_here).
  const MPI_Comm comm = domain_->comm();
  ParticleFrame local = inner_->particles();
  const Field* id = local.find("id");
  const std::vector<std::size_t> o = order_by(gather_to_root(comm, id->values));
  const auto gathered = [&](std::vector<double>& v, int width) {
    std::vector<double> all = gather_to_root(comm, v);
    v.clear();
    v.shrink_to_fit();
    return permuted(all, o, width);
  };
  ParticleFrame f;
  f.dimension = local.dimension;
  f.time = local.time;
  std::vector<double> xyz;
  xyz.reserve(3 * local.positions.size());
  for (const auto& x : local.positions) xyz.insert(xyz.end(), x.begin(), x.end());
  local.positions = {};
  const std::vector<double> all = gathered(xyz, 3);
  f.positions.resize(o.size());
  for (std::size_t k = 0; k < o.size(); ++k)
    f.positions[k] = {all[3 * k], all[3 * k + 1], all[3 * k + 2]};
  f.extents = gathered(local.extents, 1);
  // Every rank takes part in each gather, whether its own share is empty or not.
  if (inner_->system().shaped()) {
    f.half_widths = gathered(local.half_widths, 1);
    f.volumes = gathered(local.volumes, 1);
  }
  for (Field& field : local.fields)
    f.fields.push_back({field.name, field.components, gathered(field.values, field.components)});
  return f;
}

template <int D>
void DistributedDemSimulation<D>::write_streamed_frame(std::ostream& out,
                                                       const ParticleFrame& piece) const {
  const MPI_Comm comm = domain_->comm();
  const Field* id_field = piece.find("id");
  std::vector<std::uint32_t> ids(piece.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
    ids[i] = static_cast<std::uint32_t>(id_field->values[i]);
  const IdOrder order(comm, ids.data(), ids.size());
  int extents = piece.extents.empty() ? 0 : 1;  // as the gathered frame has them
  MPI_Allreduce(MPI_IN_PLACE, &extents, 1, MPI_INT, MPI_MAX, comm);
  StreamedFrame s = streamed_layout(piece);
  s.size = static_cast<std::size_t>(order.total());
  s.extents = extents != 0;
  s.parts = [&](const std::string& array,
                const std::function<void(const double*, std::size_t)>& put) {
    // This rank's values of the array, sent to rank 0 in the order of the ids.
    const FrameArray a = frame_array(piece, array);
    order.send<double>(
        [&](std::uint32_t i, std::vector<double>& v) {
          v.insert(v.end(), a.values + i * a.width, a.values + (i + 1) * a.width);
        },
        [&](std::vector<double>& v) { put(v.data(), v.size()); });
  };
  write_vtp_particles(out, s);
}

template <int D>
std::vector<Quantity> DistributedDemSimulation<D>::derived_quantities() const {
  std::vector<Quantity> q = inner_->derived_quantities();
  const BrickGrid<D>& g = domain_->grid();
  std::string dims = std::to_string(g.dims[0]);
  for (int k = 1; k < D; ++k) dims += " x " + std::to_string(g.dims[k]);
  q.push_back({"mpi_ranks", static_cast<double>(domain_->size()), "-", "bricks " + dims});
  return q;
}

template <int D>
std::vector<Quantity> DistributedDemSimulation<D>::diagnostics() const {
  const MPI_Comm comm = domain_->comm();
  std::vector<Quantity> d = inner_->diagnostics();
  for (Quantity& q : d) {
    if (q.name == "list_builds" || q.name == "newton_iterations_per_solve") continue;
    MPI_Allreduce(MPI_IN_PLACE, &q.value, 1, MPI_DOUBLE,
                  q.name == "max_overlap_ratio" ? MPI_MAX : MPI_SUM, comm);
  }
  if (inner_->system().shaped()) {
    const dem::ShapeSolveStats s = inner_->system().shape_solve_stats();
    double sums[2] = {static_cast<double>(s.solves), static_cast<double>(s.iterations)};
    MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, comm);
    for (Quantity& q : d)
      if (q.name == "newton_iterations_per_solve") q.value = sums[0] > 0 ? sums[1] / sums[0] : 0.0;
  }
  const DomainStats& st = domain_->stats();
  double times[2] = {st.exchange_seconds, st.migration_seconds};
  MPI_Allreduce(MPI_IN_PLACE, times, 2, MPI_DOUBLE, MPI_MAX, comm);
  double ghosts = static_cast<double>(st.ghosts);
  MPI_Allreduce(MPI_IN_PLACE, &ghosts, 1, MPI_DOUBLE, MPI_SUM, comm);
  const dem::DemSystem<D>& s = inner_->system();
  double bytes = s.owned() > 0 ? static_cast<double>(s.memory_bytes()) / s.owned() : 0.0;
  MPI_Allreduce(MPI_IN_PLACE, &bytes, 1, MPI_DOUBLE, MPI_MAX, comm);
  d.push_back({"mpi_ranks", static_cast<double>(domain_->size()), "-", ""});
  d.push_back({"mpi_imbalance", st.imbalance, "-",
               "most work on one rank / the mean (particles + half their list pairs), at the last "
               "list build"});
  d.push_back({"mpi_fewest_particles", static_cast<double>(st.fewest), "-",
               "the fewest particles a rank owned, at the last list build"});
  d.push_back({"mpi_rebalances", static_cast<double>(st.rebalances), "-",
               "times the brick cuts moved to even out the work"});
  d.push_back({"mpi_ghosts", ghosts, "-", "ghost copies on all ranks, at the last list build"});
  double setup = static_cast<double>(setup_particles_);
  MPI_Allreduce(MPI_IN_PLACE, &setup, 1, MPI_DOUBLE, MPI_MAX, comm);
  d.push_back({"mpi_setup_particles", setup, "-",
               "the most particles a rank held whole at set-up (by bricks: its brick's share)"});
  d.push_back({"memory_bytes_per_particle", bytes, "B",
               "particle and list arrays (ghosts included) per owned particle, the largest rank"});
  // The force loops' seconds, the slowest rank's over the mean: the imbalance as measured,
  // beside mpi_imbalance's model of it (docs/parallel.md Load balance).
  double force[2] = {s.force_seconds(), s.force_seconds()};
  MPI_Allreduce(MPI_IN_PLACE, &force[0], 1, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(MPI_IN_PLACE, &force[1], 1, MPI_DOUBLE, MPI_SUM, comm);
  d.push_back({"mpi_force_imbalance", force[1] > 0.0 ? force[0] * domain_->size() / force[1] : 1.0,
               "-", "the slowest rank's seconds in the force loops / the mean over the ranks"});
  d.push_back({"mpi_exchange_seconds", times[0], "s",
               "ghost refreshes and list-build votes (the slowest rank)"});
  d.push_back({"mpi_migration_seconds", times[1], "s",
               "migrations, ghost choices and list builds (the slowest rank)"});
  return d;
}

template <int D>
std::optional<std::string> DistributedDemSimulation<D>::health_problem() const {
  const MPI_Comm comm = domain_->comm();
  const std::optional<std::string> mine = inner_->health_problem();
  int first = mine ? domain_->rank() : domain_->size();
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == domain_->size()) return std::nullopt;
  // The lowest rank with a problem tells every rank.
  int n = first == domain_->rank() ? static_cast<int>(mine->size()) : 0;
  MPI_Bcast(&n, 1, MPI_INT, first, comm);
  std::string text =
      first == domain_->rank() ? *mine : std::string(static_cast<std::size_t>(n), ' ');
  MPI_Bcast(text.data(), n, MPI_CHAR, first, comm);
  return text;
}

template <int D>
void DistributedDemSimulation<D>::save_state(BinaryWriter& out) const {
  write_whole_state(out, inner_->system(), domain_->comm());
}

template <int D>
void DistributedDemSimulation<D>::load_state(BinaryReader& in) {
  // The plain format, of the whole system, read by streaming: each rank keeps only its brick's
  // particles (DemSimulation's state is its system's alone), the set-up's share given back
  // first.
  dem::DemSystem<D>& s = inner_->system();
  s.set_domain_link(nullptr);
  s.release_share();
  dem::Particles<D> p;
  std::vector<dem::ContactHistory<D>> walls;
  dem::PairHistories<D> pairs;
  const dem::ShareChoice<D> choice{
      [&](const dem::PositionSweep<D>& sweep) { domain_->cut_share(sweep); },
      [&](const Vec<D>& x) { return domain_->owns(x); }};
  s.load_state_share(in, choice, p, walls, pairs);
  domain_->adopt_share(s, std::move(p), std::move(walls), std::move(pairs));
  s.set_domain_link(domain_.get());
}

template class DistributedDemSimulation<2>;
template class DistributedDemSimulation<3>;

namespace {
template <int D>
std::unique_ptr<Simulation> distribute_as(std::unique_ptr<Simulation>& sim,
                                          const std::vector<int>& bricks, bool balance) {
  auto* dem = dynamic_cast<dem::DemSimulation<D>*>(sim.get());
  if (dem == nullptr) return nullptr;
  std::array<int, D> dims{};
  if (!bricks.empty()) {
    if (bricks.size() != static_cast<std::size_t>(D))
      throw InputError(fmt::format("--bricks: {} numbers for a {}D case; give {}", bricks.size(), D,
                                   D == 2 ? "AxB" : "AxBxC"));
    std::copy(bricks.begin(), bricks.end(), dims.begin());
  }
  sim.release();
  std::unique_ptr<dem::DemSimulation<D>> inner(dem);
  if (std::unique_ptr<dem::StateOnDisk<D>> whole = inner->take_state_on_disk())
    return std::make_unique<DistributedDemSimulation<D>>(std::move(inner), MPI_COMM_WORLD, dims,
                                                         balance, std::move(*whole));
  return std::make_unique<DistributedDemSimulation<D>>(std::move(inner), MPI_COMM_WORLD, dims,
                                                       balance);
}

/// "AxB[xC]" as numbers, each at least 1, whose product is the rank count.
std::vector<int> parse_bricks(const std::string& text) {
  std::vector<int> dims;
  std::size_t at = 0;
  int product = 1;
  const auto bad = [&](const std::string& why) {
    return InputError(
        fmt::format("--bricks {}: {}; give AxB (2D) or AxBxC (3D) whose product is "
                    "the number of ranks, {}",
                    text, why, mpi_size()));
  };
  while (at <= text.size()) {
    const std::size_t x = std::min(text.find('x', at), text.size());
    const std::string part = text.substr(at, x - at);
    if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos ||
        part.size() > 6)
      throw bad("not a whole number: '" + part + "'");
    dims.push_back(std::stoi(part));
    if (dims.back() < 1) throw bad("a brick count below 1");
    product *= dims.back();
    at = x + 1;
  }
  if (product != mpi_size()) throw bad(fmt::format("the product is {}", product));
  return dims;
}
}  // namespace

void share_packing_by_bricks(PackingShare& share) {
  share.bricks_2d = [] { return std::make_unique<PackingBricks<2>>(MPI_COMM_WORLD); };
  share.bricks_3d = [] { return std::make_unique<PackingBricks<3>>(MPI_COMM_WORLD); };
  share.from_packer = [](bool value) {
    int v = value ? 1 : 0;
    MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return v != 0;
  };
}

std::unique_ptr<Simulation> distribute_simulation(std::unique_ptr<Simulation> sim,
                                                  const std::string& bricks, bool balance) {
  const std::vector<int> dims = bricks.empty() ? std::vector<int>{} : parse_bricks(bricks);
  if (mpi_size() <= 1) return sim;
  if (sim->method() == "sph") {
    if (!bricks.empty())
      throw InputError("--bricks " + bricks +
                       ": an SPH run shares its chunks of rows over the ranks, not bricks "
                       "(docs/parallel.md SPH); leave --bricks out");
    return std::make_unique<DistributedSphSimulation>(std::move(sim), MPI_COMM_WORLD);
  }
  if (auto d = distribute_as<2>(sim, dims, balance)) return d;
  if (auto d = distribute_as<3>(sim, dims, balance)) return d;
  throw InputError("this simulation cannot be distributed over MPI ranks");
}

}  // namespace granflow::parallel
#endif  // GRANFLOW_HAS_MPI

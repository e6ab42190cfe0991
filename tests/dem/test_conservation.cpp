// Energy conservation (e = 1, no friction), contact history across list rebuilds and particle
// reordering, and 1 vs 2 threads.
#include <gtest/gtest.h>

#include <sstream>

#include "dem_test_util.hpp"
#include "granflow/dem/packing.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

namespace {

const Material kMat{1e8, 0.3, 2500};

/// A box [0, L]² (× [0, L] in 3D) of planes facing inwards.
template <int D>
WallSet<D> box(double l) {
  WallSet<D> w;
  for (int k = 0; k < D; ++k)
    for (int side = 0; side < 2; ++side) {
      PlaneWall<D> p;
      p.point = Vec<D>{};
      p.point[k] = side * l;
      p.normal = Vec<D>{};
      p.normal[k] = side ? -1.0 : 1.0;
      w.add_plane(p);
    }
  return w;
}

/// Elastic energy stored in the Hertz contacts: U = 8/15 E* √R* δ^{5/2} per contact.
template <int D>
double elastic_energy(const DemSystem<D>& sys, double l) {
  const auto& p = sys.particles();
  const double es_pp = kMat.youngs_modulus / (2 * (1 - 0.09));
  const double es_pw = es_pp;  // walls of the same material
  double u = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = p.r[i] + p.r[j] - norm(p.x[i] - p.x[j]);
      if (d > 0)
        u += 8.0 / 15.0 * es_pp * std::sqrt(p.r[i] * p.r[j] / (p.r[i] + p.r[j])) * std::pow(d, 2.5);
    }
    for (int k = 0; k < D; ++k)
      for (double gap : {p.x[i][k], l - p.x[i][k]}) {
        const double d = p.r[i] - gap;
        if (d > 0) u += 8.0 / 15.0 * es_pw * std::sqrt(p.r[i]) * std::pow(d, 2.5);
      }
  }
  return u;
}

template <int D>
DemSystem<D> gas(int n, double l, ListMode list, int threads, double mu, double e,
                 double r_lo = 0.3, double r_spread = 0.1) {
  ContactSettings c;
  c.friction = mu;
  c.rolling_friction = mu > 0 ? 0.05 : 0.0;
  c.beta = beta_from_restitution(e, "exact");
  auto sys = make_system<D>(kMat, c, 2e-6, kMat, NormalModel::Hertz, list, threads);
  sys.set_walls(box<D>(l));
  SplitMix64 rng(7);
  const int per_row = D == 2 ? 10 : 5;
  for (int i = 0; i < n; ++i) {
    Vec<D> x{}, vel{};
    x[0] = (i % per_row + 0.5) * l / per_row;
    x[1] = ((i / per_row) % per_row + 0.5) * l / per_row;
    if constexpr (D == 3) x[2] = (i / (per_row * per_row) + 0.5) * l / per_row;
    for (int k = 0; k < D; ++k) vel[k] = rng.uniform() - 0.5;
    sys.add_particle(x, (r_lo + r_spread * rng.uniform()) * l / per_row, 0, vel);
  }
  return sys;
}

}  // namespace

// e = 1, μ = 0, μ_r = 0, no gravity: 60 disks / 50 spheres in a box (walls of the same
// material), 30000 steps of dt ≈ t_c / 400 with hundreds of collisions: kinetic + rotational +
// Hertz elastic energy (8/15 E* √R* δ^{5/2} per contact), sampled every 500 steps, stays within
// 1e-4 of its initial value (velocity Verlet's bounded error at this resolution).
template <int D>
void check_energy(int n, ListMode list) {
  const double l = 0.1;
  auto sys = gas<D>(n, l, list, 1, 0.0, 1.0);
  const double e0 = sys.kinetic_energy() + sys.rotational_energy() + elastic_energy(sys, l);
  double worst = 0;
  std::int64_t contacts = 0;
  for (int k = 1; k <= 30000; ++k) {
    sys.step();
    if (k % 500 == 0) {
      const double e = sys.kinetic_energy() + sys.rotational_energy() + elastic_energy(sys, l);
      worst = std::max(worst, std::abs(e / e0 - 1));
      contacts += sys.contact_stats().contacts;
    }
  }
  EXPECT_LT(worst, 1e-4) << "D " << D;
  EXPECT_GT(contacts, 10) << "the particles must have collided";
}

TEST(Energy, ConservedWithoutDissipation) {
  check_energy<2>(60, ListMode::Half);
  check_energy<3>(50, ListMode::Full);
}

namespace {

/// wall | B | A with gravity pushing A against B against the wall and down onto the floor; A
/// spins so the A–B contact slides and sticks: persistent contacts with tangential history.
template <int D>
DemSystem<D> stack(ListMode list, double skin) {
  auto sys = make_system<D>(kMat, frictional_contacts(0.3, 0.1, 0.3), 2e-6, kMat,
                            NormalModel::Hertz, list, 1);
  sys.settings().skin = skin;
  WallSet<D> w = floor_walls<D>();
  PlaneWall<D> end;
  end.point = Vec<D>{};
  end.normal = v<D>(1, 0);
  w.add_plane(end);
  sys.set_walls(w);
  sys.settings().gravity = v<D>(-3.0, -9.81);
  const double r = 0.005;
  Rot<D> spin{};
  if constexpr (D == 2)
    spin = 30.0;
  else
    spin = Vec3{{5.0, 0.0, 30.0}};
  sys.add_particle(v<D>(r - 1e-6, r - 1e-6), r, 0);                      // B, id 0
  sys.add_particle(v<D>(3 * r - 3e-6, r - 1e-6), r, 0, Vec<D>{}, spin);  // A, id 1
  return sys;
}

template <int D>
void check_history_invariance(ListMode list) {
  auto plain = stack<D>(list, 1e-3);
  auto shuffled = stack<D>(list, 1e-3);
  for (int k = 0; k < 3000; ++k) {
    plain.step();
    if (k % 3 == 0) shuffled.force_rebuild(true);  // rebuild and reorder mid-contact
    shuffled.step();
  }
  const auto h1 = plain.pair_history(1, 0), h2 = shuffled.pair_history(1, 0);
  ASSERT_GT(norm(h1.xi), 0.0) << "the test needs a loaded tangential spring";
  for (int k = 0; k < D; ++k) EXPECT_EQ(h1.xi[k], h2.xi[k]) << "component " << k;
  EXPECT_EQ(rot_norm(h1.mk), rot_norm(h2.mk));
  const auto& p1 = plain.particles();
  const auto& p2 = shuffled.particles();
  for (std::uint32_t id : {0u, 1u})
    for (int k = 0; k < D; ++k)
      EXPECT_EQ(p1.x[plain.index_of(id)][k], p2.x[shuffled.index_of(id)][k]);
  EXPECT_GT(shuffled.list_builds(), 900);
  if (list == ListMode::Full) {
    // Both copies of the contact's history are exact opposites.
    const auto ha = shuffled.pair_history(1, 0), hb = shuffled.pair_history(0, 1);
    for (int k = 0; k < D; ++k) EXPECT_EQ(ha.xi[k], -hb.xi[k]);
  }
}

}  // namespace

// History: the tangential spring and rolling torque of a persistent contact are bit-identical
// whether the list is rebuilt and the particles reordered every third step or never (the
// arithmetic of a two-particle system does not depend on storage order), half and full lists.
TEST(History, SurvivesRebuildAndReorder) {
  check_history_invariance<2>(ListMode::Half);
  check_history_invariance<2>(ListMode::Full);
  check_history_invariance<3>(ListMode::Half);
  check_history_invariance<3>(ListMode::Full);
}

namespace {

/// A dense frictional bed (gaps < 8 % of the spacing) settling in a box.
template <int D>
DemSystem<D> settle_bed(ListMode list, int threads, int steps) {
  auto sys = gas<D>(D == 2 ? 100 : 125, 0.1, list, threads, 0.4, 0.3, 0.46, 0.04);
  sys.settings().gravity = v<D>(0, -9.81);
  for (int k = 0; k < steps; ++k) sys.step();
  return sys;
}

}  // namespace

// Threads: with the full list, 1 and 2 threads give bit-identical states (each particle sums its
// own row in the same order); with the half list, several threads sum by chunks of rows with
// halos (test_threads.cpp), in another order than one thread, so positions agree to 1e-10 m
// after 1500 steps (round-off only: over this short run it has not been amplified).
TEST(Threads, OneAndTwoAgree) {
  {
    auto a = settle_bed<2>(ListMode::Full, 1, 1500);
    auto b = settle_bed<2>(ListMode::Full, 2, 1500);
    EXPECT_GT(a.contact_stats().contacts, 20u) << "the test needs contacts";
    ASSERT_NO_FATAL_FAILURE(expect_identical_state(a, b, true));
  }
  for (int dim : {2, 3}) {
    double worst = 0;
    if (dim == 2) {
      auto a = settle_bed<2>(ListMode::Half, 1, 1500);
      auto b = settle_bed<2>(ListMode::Half, 2, 1500);
      for (std::size_t i = 0; i < a.size(); ++i)
        worst = std::max(
            worst, norm(a.particles().x[i] - b.particles().x[b.index_of(a.particles().id[i])]));
    } else {
      auto a = settle_bed<3>(ListMode::Half, 1, 1500);
      auto b = settle_bed<3>(ListMode::Half, 2, 1500);
      for (std::size_t i = 0; i < a.size(); ++i)
        worst = std::max(
            worst, norm(a.particles().x[i] - b.particles().x[b.index_of(a.particles().id[i])]));
    }
    EXPECT_LT(worst, 1e-10) << "D " << dim;
  }
}

// A set-up by bricks finds where a state's positions and radii lie before any share
// (scan_state) and sweeps them from there (StateOnDisk::sweep, a chunk of each array at a
// time): the saved ones, with the mass summed in their order; a state cut short passes a scan
// of the particle arrays alone and is refused by one read to the end (the packer's check).
TEST(Checkpoint, ScanGivesPositionsRadiiAndMassAndFindsATruncatedState) {
  auto a = settle_bed<3>(ListMode::Half, 1, 300);
  std::stringstream buf;
  BinaryWriter w(buf);
  a.save_state(w);
  const std::string bytes = buf.str();
  auto b = gas<3>(125, 0.1, ListMode::Half, 1, 0.4, 0.3, 0.46, 0.04);  // the same set-up
  std::istringstream whole(bytes);
  StateOnDisk<3> disk;
  disk.read = [&](const std::function<void(BinaryReader&)>& state) {
    whole.clear();
    whole.seekg(0);
    BinaryReader in(whole);
    state(in);
  };
  double mass = 0.0;
  disk.read([&](BinaryReader& in) { mass = b.scan_state(in, &disk, true); });
  double sum = 0.0;
  for (double m : a.particles().m) sum += m;
  EXPECT_EQ(mass, sum);
  ASSERT_EQ(disk.count, a.size());
  std::vector<Vec<3>> x;
  std::vector<double> r;
  disk.sweep([&](const Vec<3>& xi, double ri) {
    x.push_back(xi);
    r.push_back(ri);
  });
  ASSERT_EQ(x.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(x[i], a.particles().x[i]) << i;
    EXPECT_EQ(r[i], a.particles().r[i]) << i;
  }
  EXPECT_GT(a.contact_stats().contacts, 20u) << "the state needs a list with pairs";
  const std::string cut = bytes.substr(0, bytes.size() - 16);
  std::istringstream arrays(cut), to_end(cut);
  BinaryReader arrays_in(arrays), to_end_in(to_end);
  EXPECT_NO_THROW(b.scan_state(arrays_in, nullptr, false));
  EXPECT_THROW(b.scan_state(to_end_in, nullptr, true), RunError);
}

// Restart: save_state / load_state mid-run continues bit for bit.
TEST(Checkpoint, RestartIsBitIdentical) {
  auto a = settle_bed<2>(ListMode::Half, 1, 1000);
  std::stringstream buf;
  BinaryWriter w(buf);
  a.save_state(w);
  auto b = gas<2>(100, 0.1, ListMode::Half, 1, 0.4, 0.3, 0.46, 0.04);  // same set-up
  b.settings().gravity = v<2>(0, -9.81);
  BinaryReader r(buf);
  b.load_state(r);
  for (int k = 0; k < 1000; ++k) {
    a.step();
    b.step();
  }
  EXPECT_EQ(a.time(), b.time());
  ASSERT_NO_FATAL_FAILURE(expect_identical_state(a, b));
}

// Periodic boundaries (docs/dem.md "Periodic axes"): a collision across a periodic face equals
// the same collision in the interior; a periodic slab bed conserves momentum along the periodic
// axis; contact history survives a wrap mid-contact; threads and restart with periodic axes.
#include <gtest/gtest.h>

#include <sstream>

#include "dem_test_util.hpp"
#include "granflow/dem/packing.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

namespace {

const Material kMat{1e8, 0.3, 2500};

ContactSettings frictional() {
  return frictional_contacts(0.4, 0.05, 0.5);
}

/// Two particles (radius 2 mm) colliding obliquely along axis `k`, A spinning, both drifting
/// at −2 m/s along k so that they cross the face during the collision. `centre` is where the
/// midpoint is at the start; periodic: axis k is periodic over [0, L).
template <int D>
std::vector<Vec<D>> collision_forces(int k, double centre, bool periodic, ListMode list,
                                     int threads) {
  const double l = 0.02, r = 0.002;
  auto sys =
      make_system<D>(kMat, frictional(), 1e-6, {kInf, 0.0, 0.0}, NormalModel::Hertz, list, threads);
  if (periodic) sys.settings().periodic.set(k, 0.0, l);
  Vec<D> xa{}, xb{}, va{}, vb{};
  xa[k] = centre + 0.0025;
  xb[k] = centre - 0.0025;
  const int o = (k + 1) % D;  // oblique: offset across the approach direction
  xa[o] = 0.005 + 0.0008;
  xb[o] = 0.005 - 0.0008;
  va[k] = -2.5;
  vb[k] = -1.5;
  Rot<D> spin{};
  if constexpr (D == 2)
    spin = 200.0;
  else
    spin = Vec3{{100.0, 50.0, 200.0}};
  sys.add_particle(xa, r, 0, va, spin);
  sys.add_particle(xb, r, 0, vb);
  std::vector<Vec<D>> f;
  for (int s = 0; s < 2000; ++s) {
    sys.step();
    f.push_back(sys.particles().f[sys.index_of(0)]);
  }
  return f;
}

template <int D>
void check_collision_across_face(int k) {
  // Periodic over [0, 0.02): the midpoint starts at 0.001 and reaches the face at t = 0.5 ms,
  // the contact (t ≈ 1 ms, t_c ≈ 0.13 ms) straddles it; the interior reference starts at 0.011.
  const auto ref = collision_forces<D>(k, 0.011, false, ListMode::Half, 1);
  double peak = 0.0, peak_t = 0.0;
  for (const auto& f : ref) {
    peak = std::max(peak, norm(f));
    Vec<D> ft = f;
    ft[k] = 0.0;
    peak_t = std::max(peak_t, norm(ft));
  }
  ASSERT_GT(peak, 0.1) << "the particles must collide";
  ASSERT_GT(peak_t, 0.01 * peak) << "the collision must be oblique (tangential force)";
  for (auto [list, threads] : {std::pair{ListMode::Half, 1}, std::pair{ListMode::Full, 2}}) {
    const auto per = collision_forces<D>(k, 0.001, true, list, threads);
    double worst = 0.0;
    for (std::size_t s = 0; s < ref.size(); ++s) worst = std::max(worst, norm(per[s] - ref[s]));
    // Round-off only: the drift x + vΔt rounds differently at 0.0035 m and at 0.0135 m, and
    // the same Δx added 1300 times during the approach drifts by up to 1e-15 m (measured with
    // numpy: 1e-16 vs 1e-15 m); against overlaps of ~5e-6 m that is ~3e-10 of the force, so
    // the tolerance is 1e-8 of the peak force (measured: 1.3e-9 in 2D, below 1e-9 in 3D).
    EXPECT_LT(worst, 1e-8 * peak) << "D " << D << " axis " << k << " list "
                                  << (list == ListMode::Half ? "half" : "full");
  }
}

}  // namespace

// Two spheres (disks) colliding obliquely, with spin, across a periodic face give the force
// history of the same collision in the interior of a non-periodic system, to round-off
// (max |ΔF| < 1e-8 × peak force over 2000 steps), half list 1 thread and full list 2 threads.
TEST(Periodic, CollisionAcrossFaceMatchesInterior) {
  check_collision_across_face<3>(2);
  check_collision_across_face<3>(0);
  check_collision_across_face<2>(0);
}

namespace {

/// A slab bed: 96 spheres (radius 0.9–1.1 mm) in a box walled in x (0, 0.03) and y (floor at 0)
/// and periodic in z over [0, 0.01), falling under gravity with random velocities and a mean
/// z velocity of 0.3 m/s. Walls are frictionless, so nothing but particles acts along z.
DemSystem<3> slab_bed(ListMode list, int threads) {
  auto sys = make_system<3>(kMat, frictional(), 2e-6, kMat, NormalModel::Hertz, list, threads);
  ContactSettings smooth = frictional();
  smooth.friction = 0.0;
  smooth.rolling_friction = 0.0;
  sys.set_wall_settings(0, kMat, smooth);
  sys.settings().gravity = v<3>(0, -9.81, 0);
  sys.settings().periodic.set(2, 0.0, 0.01);
  WallSet<3> w = floor_walls<3>();
  for (int side = 0; side < 2; ++side) {
    PlaneWall<3> p;
    p.point = v<3>(side * 0.03, 0, 0);
    p.normal = v<3>(side ? -1.0 : 1.0, 0, 0);
    w.add_plane(p);
  }
  sys.set_walls(w);
  SplitMix64 rng(11);
  for (int i = 0; i < 96; ++i) {
    const Vec<3> x = v<3>((i % 12 + 0.5) * 0.0025, (i / 48 + 0.5) * 0.0025 + 0.001,
                          ((i / 12) % 4 + 0.5) * 0.0025);
    const Vec<3> vel =
        v<3>(rng.uniform() - 0.5, 0.2 * (rng.uniform() - 0.5), rng.uniform() - 0.5 + 0.3);
    sys.add_particle(x, 0.0009 + 0.0002 * rng.uniform(), 0, vel);
  }
  return sys;
}

double momentum_z(const DemSystem<3>& sys) {
  double p = 0.0;
  for (std::size_t i = 0; i < sys.size(); ++i) p += sys.particles().m[i] * sys.particles().v[i][2];
  return p;
}

}  // namespace

// Momentum along the periodic axis of a slab bed (gravity along −y, frictionless walls in x and
// y, particle friction and rolling resistance) is conserved to round-off: |ΔP_z| < 1e-12 of
// Σ m|v_z(0)| over 20000 steps (0.04 s: the bed lands, packs, and streams across the faces).
// The test also asserts that particles wrapped, that contacts across the faces carried force
// (their overlaps exist) and that overlaps stayed small (< 5 % of a diameter; a missed image
// would let particles interpenetrate across the face).
TEST(Periodic, SlabBedConservesMomentumAlongPeriodicAxis) {
  auto sys = slab_bed(ListMode::Half, 1);
  const double p0 = momentum_z(sys);
  double scale = 0.0;
  for (std::size_t i = 0; i < sys.size(); ++i)
    scale += sys.particles().m[i] * std::abs(sys.particles().v[i][2]);
  double worst = 0.0, worst_overlap = 0.0;
  int wraps = 0, cross_contacts = 0;
  std::vector<double> z_prev(sys.size());
  auto z_of = [&](std::uint32_t id) { return sys.particles().x[sys.index_of(id)][2]; };
  for (std::uint32_t id = 0; id < sys.size(); ++id) z_prev[id] = z_of(id);
  for (int s = 1; s <= 20000; ++s) {
    sys.step();
    if (s % 50 == 0) {
      worst = std::max(worst, std::abs(momentum_z(sys) - p0));
      worst_overlap = std::max(worst_overlap, sys.contact_stats().max_overlap_ratio);
      const auto& p = sys.particles();
      for (std::uint32_t id = 0; id < sys.size(); ++id) {
        const double z = z_of(id);
        if (std::abs(z - z_prev[id]) > 0.005) ++wraps;
        z_prev[id] = z;
      }
      for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j) {
          const double dz = p.x[i][2] - p.x[j][2];
          if (std::abs(dz) < 0.005) continue;  // only pairs that meet across a face
          Vec<3> d = p.x[i] - p.x[j];
          d[2] -= dz > 0 ? 0.01 : -0.01;
          if (norm(d) < p.r[i] + p.r[j]) ++cross_contacts;
        }
    }
  }
  std::printf(
      "slab: |dPz| = %.3g of sum m|vz| = %.3g, wraps %d, cross-face contacts %d, max "
      "overlap %.3g\n",
      worst / scale, scale, wraps, cross_contacts, worst_overlap);
  EXPECT_LT(worst, 1e-12 * scale) << "P_z(0) = " << p0;
  EXPECT_GT(wraps, 50) << "particles must cross the periodic faces";
  EXPECT_GT(cross_contacts, 20) << "contacts across the faces must occur";
  EXPECT_LT(worst_overlap, 0.05);
  double ymax = 0;
  for (const auto& x : sys.particles().x) ymax = std::max(ymax, x[1]);
  EXPECT_LT(ymax, 0.01) << "the bed must have landed";
}

// Threads with periodic axes: full list 1 vs 2 threads bit-identical; half list 1 vs 2 threads
// within 1e-10 m after 3000 steps (summation order only).
TEST(Periodic, OneAndTwoThreadsAgree) {
  auto a = slab_bed(ListMode::Full, 1), b = slab_bed(ListMode::Full, 2);
  auto c = slab_bed(ListMode::Half, 1), d = slab_bed(ListMode::Half, 2);
  for (int s = 0; s < 3000; ++s) {
    a.step();
    b.step();
    c.step();
    d.step();
  }
  ASSERT_NO_FATAL_FAILURE(expect_identical_state(a, b, true));
  double worst = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    Vec<3> e = c.particles().x[i] - d.particles().x[d.index_of(c.particles().id[i])];
    c.settings().periodic.minimum_image(e);
    worst = std::max(worst, norm(e));
  }
  EXPECT_LT(worst, 1e-10);
}

// Restart with periodic axes: save_state / load_state after 3000 steps of the slab bed, then
// 3000 more steps in both: positions, velocities and the periodic box bit-identical; a case
// with other periodic bounds refuses the checkpoint.
TEST(Periodic, RestartIsBitIdentical) {
  auto a = slab_bed(ListMode::Half, 1);
  for (int s = 0; s < 3000; ++s) a.step();
  std::stringstream buf;
  BinaryWriter w(buf);
  a.save_state(w);
  const std::string bytes = buf.str();
  auto b = slab_bed(ListMode::Half, 1);
  {
    std::istringstream in(bytes);
    BinaryReader r(in);
    b.load_state(r);
  }
  for (int s = 0; s < 3000; ++s) {
    a.step();
    b.step();
  }
  EXPECT_EQ(a.time(), b.time());
  ASSERT_NO_FATAL_FAILURE(expect_identical_state(a, b));
  auto other = slab_bed(ListMode::Half, 1);
  other.settings().periodic.set(2, 0.0, 0.011);
  std::istringstream in(bytes);
  BinaryReader r(in);
  EXPECT_THROW(other.load_state(r), RunError);
}

// A periodic length below 2 × (largest diameter + skin) is refused when the list is built.
TEST(Periodic, TooShortLengthIsRefused) {
  auto sys = make_system<3>(kMat, frictional(), 1e-6);
  sys.settings().periodic.set(2, 0.0, 0.0081);  // needs 2 × (0.004 + 1e-4) = 0.0082
  sys.add_particle(v<3>(0, 0, 0.001), 0.002, 0);
  EXPECT_THROW(sys.step(), RunError);
}

namespace {

/// wall | B | A on a floor, pressed against the wall by gravity (−3, −9.81, 0), A spinning so
/// the A–B contact loads its tangential and rolling springs, both sliding along +z at 1 m/s
/// (from z0 + the A/B offsets). Periodic: z periodic over [1/16, 1/8) m.
DemSystem<3> sliding_pair(ListMode list, bool periodic, double z0) {
  auto sys = make_system<3>(kMat, frictional_contacts(0.3, 0.1, 0.3), 2e-6, kMat,
                            NormalModel::Hertz, list, 1);
  sys.settings().skin = 1e-3;
  if (periodic) sys.settings().periodic.set(2, 0.0625, 0.125);
  WallSet<3> w = floor_walls<3>();
  PlaneWall<3> end;
  end.point = Vec<3>{};
  end.normal = v<3>(1, 0, 0);
  w.add_plane(end);
  sys.set_walls(w);
  sys.settings().gravity = v<3>(-3.0, -9.81, 0.0);
  const double r = 0.005;
  sys.add_particle(v<3>(r - 1e-6, r - 1e-6, z0 + 0.0004), r, 0, v<3>(0, 0, 1.0));  // B, id 0
  sys.add_particle(v<3>(3 * r - 3e-6, r - 1e-6, z0), r, 0, v<3>(0, 0, 1.0),
                   Vec3{{5.0, 2.0, 30.0}});  // A, id 1
  return sys;
}

}  // namespace

// History survives a wrap mid-contact, bit for bit. The periodic box is z ∈ [1/16, 1/8) m, so
// every position in it shares one binary exponent, and the reference (not periodic) runs the
// same pair 1/32 m lower, in the same binade: there, and across the wrap (x − L is exact for a
// position just past the upper face, and the drift adds Δx to the shifted position), every
// operation rounds identically, and the minimum image of a pair straddling the face is exact.
// So the periodic run, with the list rebuilt and the particles reordered every third step,
// must give bit-identical tangential and rolling springs, positions (shifted by 1/32 m) and
// velocities to the reference after both particles have crossed the face (at t ≈ 3 ms of 6).
TEST(Periodic, HistorySurvivesWrapMidContact) {
  for (ListMode list : {ListMode::Half, ListMode::Full}) {
    const double z0 = 0.125 - 0.003;
    auto per = sliding_pair(list, true, z0);
    auto ref = sliding_pair(list, false, z0 - 0.03125);
    bool contact_at_wrap = false;
    for (int s = 0; s < 3000; ++s) {
      const double za = per.particles().x[per.index_of(1)][2];
      if (s % 3 == 0) per.force_rebuild(true);
      per.step();
      ref.step();
      if (per.particles().x[per.index_of(1)][2] < za - 0.03)  // A has just wrapped
        contact_at_wrap = norm(per.pair_history(1, 0).xi) > 0.0;
    }
    EXPECT_TRUE(contact_at_wrap) << "A must wrap while in contact with B";
    const auto hp = per.pair_history(1, 0), hr = ref.pair_history(1, 0);
    ASSERT_GT(norm(hr.xi), 0.0) << "the test needs a loaded tangential spring";
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(hp.xi[k], hr.xi[k]) << "xi " << k;
      EXPECT_EQ(hp.mk[k], hr.mk[k]) << "mk " << k;
    }
    for (std::uint32_t id : {0u, 1u}) {
      const auto& xp = per.particles().x[per.index_of(id)];
      const auto& xr = ref.particles().x[ref.index_of(id)];
      EXPECT_LT(xp[2], 0.07) << "particle " << id << " must have wrapped";
      EXPECT_EQ(xp[0], xr[0]);
      EXPECT_EQ(xp[1], xr[1]);
      EXPECT_EQ(xp[2] + 0.03125, xr[2]);
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(per.particles().v[per.index_of(id)][k], ref.particles().v[ref.index_of(id)][k]);
    }
    EXPECT_GT(per.list_builds(), 900);
  }
}

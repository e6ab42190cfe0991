// The half-list force loop on several threads (chunks of rows with halos, shared out by
// ChunkQueue): the sums do not depend on which thread ran which chunk, so any number of threads
// above one gives the same bits; one thread sums in another order, so it agrees to round-off.
#include <gtest/gtest.h>

#include "dem_test_util.hpp"
#include "granflow/dem/packing.hpp"

namespace granflow::dem::test {
namespace {

const Material kGrain{5.84e6, 0.3, 2700};

/// A wide bed of two radii settling on a floor between side walls: some 3000 particles, so
/// several chunks of rows with halos between them.
template <int D>
DemSystem<D> wide_bed(int threads) {
  auto sys = make_system<D>(kGrain, frictional_contacts(0.4, 0.05, 0.3), 1e-5, kGrain,
                            NormalModel::Hertz, ListMode::Half, threads);
  sys.settings().gravity = v<D>(0.3, -9.81, 0.1);
  sys.settings().reorder_interval = 2;  // reorders during the run too
  const double d = 0.002;
  const int along = D == 2 ? 150 : 40, up = D == 2 ? 20 : 8, across = D == 2 ? 1 : 10;
  WallSet<D> w;
  for (int k = 0; k < D; ++k)
    for (int side = 0; side < 2; ++side) {
      PlaneWall<D> p;
      p.point = Vec<D>{};
      const int cells = k == 0 ? along : k == 1 ? 2 * up : across;
      p.point[k] = side * cells * d;
      p.normal = Vec<D>{};
      p.normal[k] = side ? -1.0 : 1.0;
      w.add_plane(p);
    }
  sys.set_walls(w);
  SplitMix64 rng(5);
  for (int a = 0; a < along; ++a)
    for (int b = 0; b < up; ++b)
      for (int z = 0; z < across; ++z) {
        Vec<D> x{}, vel{};
        x[0] = (a + 0.5) * d;
        x[1] = (b + 0.5) * d * 0.97;  // slightly overlapping rows: contacts from step 1
        if constexpr (D == 3) x[2] = (z + 0.5) * d;
        for (int k = 0; k < D; ++k) vel[k] = 0.2 * (rng.uniform() - 0.5);
        sys.add_particle(x, (rng.uniform() < 0.5 ? 0.5 : 0.4) * d, 0, vel);
      }
  return sys;
}

template <int D>
void expect_same_bits_by_id(const DemSystem<D>& a, const DemSystem<D>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = b.index_of(a.particles().id[i]);
    ASSERT_LT(j, b.size());
    for (int k = 0; k < D; ++k) {
      ASSERT_EQ(a.particles().x[i][k], b.particles().x[j][k]) << "id " << a.particles().id[i];
      ASSERT_EQ(a.particles().v[i][k], b.particles().v[j][k]) << "id " << a.particles().id[i];
    }
    ASSERT_EQ(rot_norm(a.particles().w[i]), rot_norm(b.particles().w[j]));
  }
}

template <int D>
void check_threads(int steps) {
  auto one = wide_bed<D>(1), two = wide_bed<D>(2), three = wide_bed<D>(3);
  for (int s = 0; s < steps; ++s) {
    one.step();
    two.step();
    three.step();
  }
  EXPECT_GT(two.contact_stats().contacts, 500u) << "the test needs contacts across chunks";
  EXPECT_GT(two.list_builds(), 2) << "the test needs list builds and reorders";
  ASSERT_NO_FATAL_FAILURE(expect_same_bits_by_id(two, three));
  double worst = 0.0;
  for (std::size_t i = 0; i < one.size(); ++i)
    worst = std::max(
        worst, norm(one.particles().x[i] - two.particles().x[two.index_of(one.particles().id[i])]));
  // Only the order of the sums differs: round-off, not yet amplified over this short run.
  EXPECT_LT(worst, 1e-10) << "D " << D;
}

TEST(ChunkedForces, TwoAndThreeThreadsGiveTheSameBits2D) {
  check_threads<2>(600);
}
TEST(ChunkedForces, TwoAndThreeThreadsGiveTheSameBits3D) {
  check_threads<3>(300);
}

// The contact statistics (the health check's overlap limit) are scanned in thread shares
// joined in row order: the same count and the same worst contact on any number of threads.
TEST(ContactStats, SameOnAnyNumberOfThreads) {
  auto sys = wide_bed<2>(2);
  for (int s = 0; s < 200; ++s) sys.step();
  sys.settings().threads = 1;
  const ContactStats one = sys.contact_stats();
  ASSERT_GT(one.contacts, 500u);
  for (int t : {2, 3}) {
    sys.settings().threads = t;
    const ContactStats c = sys.contact_stats();
    EXPECT_EQ(c.contacts, one.contacts) << t << " threads";
    EXPECT_EQ(c.max_overlap_ratio, one.max_overlap_ratio) << t << " threads";
    EXPECT_EQ(c.worst_id, one.worst_id) << t << " threads";
    EXPECT_EQ(c.worst_partner, one.worst_partner) << t << " threads";
  }
}

}  // namespace
}  // namespace granflow::dem::test

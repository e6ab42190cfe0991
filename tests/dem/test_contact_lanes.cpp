// The four-at-a-time contact kernel (contact/contact_lanes.hpp, AVX2) against the scalar one:
// the same bits, so that the speed-up changes no result.
#include <gtest/gtest.h>

#include "dem_test_util.hpp"
#include "granflow/dem/contact/lanes_available.hpp"
#include "granflow/dem/packing.hpp"

namespace granflow::dem::test {
namespace {

const Material kGrain{5.84e6, 0.3, 2700};

/// A dense bed of two radii (a species table of 2) falling and settling in a box, with a second
/// material on every third particle when `two_materials` (the per-lane parameter gather).
template <int D>
DemSystem<D> bed(int lane_width, int threads, bool two_materials) {
  ContactSettings c = frictional_contacts(0.4, 0.05, 0.3);
  c.rolling_damping = 0.3;
  auto sys = make_system<D>(kGrain, c, 1e-5, kGrain, NormalModel::Hertz, ListMode::Half, threads);
  sys.settings().lane_width = lane_width;
  sys.settings().gravity = v<D>(0.5, -9.81, 0.2);
  if (two_materials) {
    sys.add_material({2e7, 0.25, 2500});
    ContactSettings slick = c;
    slick.friction = 0.1;
    slick.rolling_friction = 0.0;  // μ_r = 0 in some lanes only
    sys.set_pair_settings(0, 1, slick);
    sys.set_pair_settings(1, 1, c);
    sys.set_wall_settings(1, kGrain, slick);
  }
  const double l = 0.03, d = 0.002;
  WallSet<D> w;
  for (int k = 0; k < D; ++k)
    for (int side = 0; side < 2; ++side) {
      PlaneWall<D> p;
      p.point = Vec<D>{};
      p.point[k] = side * (k == 1 ? 2 * l : l);
      p.normal = Vec<D>{};
      p.normal[k] = side ? -1.0 : 1.0;
      w.add_plane(p);
    }
  sys.set_walls(w);
  SplitMix64 rng(11);
  const int per_row = static_cast<int>(l / d);
  const int layers = D == 2 ? 30 : 8;
  int n = 0;
  for (int a = 0; a < per_row; ++a)
    for (int b = 0; b < layers; ++b)
      for (int z = 0; z < (D == 3 ? per_row : 1); ++z) {
        Vec<D> x{}, vel{};
        x[0] = (a + 0.5) * d;
        x[1] = (b + 0.5) * d * 0.97;  // slightly overlapping rows: contacts from step 1
        if constexpr (D == 3) x[2] = (z + 0.5) * d;
        for (int k = 0; k < D; ++k) vel[k] = 0.2 * (rng.uniform() - 0.5);
        const double r = (rng.uniform() < 0.5 ? 0.5 : 0.4) * d;
        sys.add_particle(x, r, two_materials && n % 3 == 0 ? 1 : 0, vel);
        ++n;
      }
  return sys;
}

template <int D>
void expect_same_bits(int lane_width, bool two_materials, int threads) {
  auto a = bed<D>(0, threads, two_materials);
  auto b = bed<D>(lane_width, threads, two_materials);
  for (int k = 0; k < 1500; ++k) {
    a.step();
    b.step();
  }
  EXPECT_EQ(a.lane_width(), 0);
  ASSERT_EQ(b.lane_width(), lane_width) << "the lane kernel should run here";
  EXPECT_GT(a.contact_stats().contacts, a.size() / 4) << "the test needs contacts";
  ASSERT_NO_FATAL_FAILURE(expect_identical_state(a, b));
  const auto& pa = a.particles();
  const auto& pb = b.particles();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(rot_to3(pa.w[i]), rot_to3(pb.w[i])) << "spin of particle " << i;
    for (int w = 0; w < a.walls().count(); ++w) {
      const auto &ha = a.wall_history(i, w), &hb = b.wall_history(i, w);
      ASSERT_EQ(ha.xi, hb.xi) << "wall spring, particle " << i;
      ASSERT_EQ(rot_to3(ha.mk), rot_to3(hb.mk)) << "wall rolling spring, particle " << i;
    }
  }
  // Every pair's springs, through the list of the particles a few diameters apart.
  std::size_t loaded = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = i + 1; j < std::min(a.size(), i + 40); ++j) {
      const auto ha = a.pair_history(pa.id[i], pa.id[j]);
      const auto hb = b.pair_history(pa.id[i], pa.id[j]);
      ASSERT_EQ(ha.xi, hb.xi) << "pair spring " << i << " " << j;
      ASSERT_EQ(rot_to3(ha.mk), rot_to3(hb.mk)) << "pair rolling spring " << i << " " << j;
      loaded += norm2(ha.xi) > 0.0;
    }
  EXPECT_GT(loaded, a.size() / 8) << "the test needs loaded tangential springs";
}

}  // namespace

// 1500 steps of a settling bed: positions, velocities, spins and every tangential and rolling
// spring (pairs and walls) are bit-identical with and without the lane kernel (four lanes with
// AVX2, eight with AVX-512), in 2D and 3D, on 1 and 2 threads, with one material (parameters
// broadcast) and two (gathered per lane).
static void check_width(int lane_width) {
  for (bool two : {false, true})
    for (int threads : {1, 2}) {
      SCOPED_TRACE(testing::Message() << "two materials " << two << ", threads " << threads);
      ASSERT_NO_FATAL_FAILURE(expect_same_bits<2>(lane_width, two, threads));
      ASSERT_NO_FATAL_FAILURE(expect_same_bits<3>(lane_width, two, threads));
    }
}

TEST(ContactLanes, FourLanesBitIdenticalToScalarKernel) {
  if (!GRANFLOW_HAS_LANES) GTEST_SKIP() << "a clang build runs the one-contact loop only";
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2: the scalar kernel always runs";
  check_width(4);
}

TEST(ContactLanes, EightLanesBitIdenticalToScalarKernel) {
  if (!GRANFLOW_HAS_LANES) GTEST_SKIP() << "a clang build runs the one-contact loop only";
  if (!__builtin_cpu_supports("avx512f") || !__builtin_cpu_supports("avx512dq"))
    GTEST_SKIP() << "no AVX-512: at most four lanes run";
  check_width(8);
}

}  // namespace granflow::dem::test

// Packing (docs/dem.md "Packing"): a coarse 2D column and a drum fill, deterministic per seed.
#include <gtest/gtest.h>

#include <chrono>
#include <numeric>
#include <string>
#include <vector>

#include "dem_test_util.hpp"
#include "granflow/dem/packing.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

namespace {

const Material kAl{5.84e6, 0.3, 2700};

template <int D>
DemSystem<D> column_system(const PackingRequest& req, double dt) {
  ContactSettings c;
  c.friction = 0.4;
  c.rolling_friction = 0.05;
  c.beta = beta_from_restitution(0.12, "exact");
  DemSettings<D> s;
  s.time_step = dt;
  s.gravity = v<D>(0, -9.81);
  s.skin = 0.25 * req.diameters[0];
  s.threads = 1;
  DemSystem<D> sys(s);
  sys.add_material(kAl);
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, kAl, c);
  WallSet<D> w;
  auto add = [&](Vec<D> p, Vec<D> n) {
    PlaneWall<D> pl;
    pl.point = p;
    pl.normal = n;
    pl.removal_time = 0.0;  // a gate: stands during packing (t < 0)
    w.add_plane(pl);
  };
  if (req.drum) {
    DrumWall d;
    d.present = true;
    d.radius = req.radius;
    d.omega = 6.28;
    w.set_drum(d);
  } else {
    add(v<D>(0, 0), v<D>(0, 1));
    add(v<D>(0, 0), v<D>(1, 0));
    add(v<D>(req.width, 0), v<D>(-1, 0));
  }
  sys.set_walls(w);
  return sys;
}

PackingRequest coarse_column() {
  PackingRequest req;
  req.width = 0.2;
  req.height = 0.1;
  req.diameters = {0.0048, 0.009};  // the paper's mixture at dem.diameter_scale = 3
  req.mass_fractions = {0.6, 0.4};
  req.seed = 1;
  return req;
}

PackingRequest coarse_drum() {
  PackingRequest req;
  req.drum = true;
  req.radius = 0.125;
  req.fill_fraction = 0.2;
  req.diameters = {0.0048, 0.009};
  req.mass_fractions = {0.6, 0.4};
  return req;
}

}  // namespace

// The mixture has the exact composition: number fractions ∝ w_k / d_k² (2D), counts rounded.
TEST(Packing, MixtureComposition) {
  SplitMix64 rng(3);
  const auto r = mixture_radii<2>({0.0016, 0.003}, {0.6, 0.4}, 1000, rng);
  const double n_small = 0.6 / (0.0016 * 0.0016), n_big = 0.4 / (0.003 * 0.003);
  const auto small = std::count(r.begin(), r.end(), 0.0008);
  EXPECT_NEAR(small, 1000 * n_small / (n_small + n_big), 0.5);
}

// A coarse column (≈ 600 disks) packs in a few seconds: inside the box, top surface within one
// large diameter of the target height, at rest (fastest particle < 0.05 m/s), overlaps < 15 %
// of the diameter (E = 5.84 MPa with the Hertz sphere law: the static overlap under the
// column's weight is ≈ 5 % at the base, 11 % measured at the worst contact), mass fractions within
// 0.05 of the target after trimming, and identical when repeated with the same seed (different with
// another).
TEST(Packing, CoarseColumnIsDeterministicAndAtHeight) {
  const auto req = coarse_column();
  const auto t0 = std::chrono::steady_clock::now();
  auto sys = column_system<2>(req, 3.75e-5);
  pack<2>(sys, req);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("coarse column: %zu disks packed in %.2f s wall\n", sys.size(), secs);
  const auto& p = sys.particles();
  EXPECT_GT(p.size(), 400u);
  EXPECT_LT(p.size(), 900u);
  double top = 0, vmax = 0, mass_small = 0, mass = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.x[i][0], 0.0);
    EXPECT_LE(p.x[i][0], req.width);
    EXPECT_GE(p.x[i][1], 0.0);
    top = std::max(top, p.x[i][1] + p.r[i]);
    vmax = std::max(vmax, norm(p.v[i]));
    mass += p.m[i];
    if (p.r[i] < 0.003) mass_small += p.m[i];
  }
  EXPECT_NEAR(top, req.height, 0.009);
  EXPECT_LT(vmax, 0.05);
  EXPECT_NEAR(mass_small / mass, 0.6, 0.05);
  EXPECT_LT(sys.contact_stats().max_overlap_ratio, 0.15);
  EXPECT_EQ(sys.time(), 0.0);

  auto again = column_system<2>(req, 3.75e-5);
  pack<2>(again, req);
  ASSERT_EQ(again.size(), sys.size());
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(again.particles().x[i][0], p.x[i][0]);
  auto other_req = req;
  other_req.seed = 2;
  auto other = column_system<2>(other_req, 3.75e-5);
  pack<2>(other, other_req);
  bool differs = other.size() != sys.size();
  for (std::size_t i = 0; !differs && i < p.size(); ++i)
    differs = other.particles().x[i][0] != p.x[i][0];
  EXPECT_TRUE(differs);
}

// The drum is filled to its fill fraction: the particles' area / packing fraction of the bed
// is within 15 % of f π R² (the level is set by area, the bed's porosity is ~0.18), all inside.
TEST(Packing, DrumFill) {
  const PackingRequest req = coarse_drum();
  auto sys = column_system<2>(req, 3.75e-5);
  pack<2>(sys, req);
  const auto& p = sys.particles();
  double area = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    area += M_PI * p.r[i] * p.r[i];
    EXPECT_LE(norm(p.x[i]), req.radius);
  }
  EXPECT_NEAR(area / 0.82 / (0.2 * M_PI * req.radius * req.radius), 1.0, 0.15);
  EXPECT_NEAR(circle_fill_level(1.0, M_PI / 2), 0.0, 1e-12);
}

namespace {

/// Solid fraction of a packed 2D column in the window [2 d, W − 2 d] × [2 d, H − 3 d]
/// (d: the largest diameter), away from the walls and the trimmed top: Σ π r² of the disks
/// whose centre lies in the window, over the window's area.
double window_solid_fraction(const DemSystem<2>& sys, const PackingRequest& req) {
  const double d = req.diameters[1];
  const double x0 = 2 * d, x1 = req.width - 2 * d, y0 = 2 * d, y1 = req.height - 3 * d;
  double a = 0;
  const auto& p = sys.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.x[i][0] >= x0 && p.x[i][0] < x1 && p.x[i][1] >= y0 && p.x[i][1] < y1)
      a += M_PI * p.r[i] * p.r[i];
  return a / ((x1 - x0) * (y1 - y0));
}

}  // namespace

// The paper's preparation: settling under g* = 0.1 m/s² (rest speed scaled with it to 2e-4
// m/s), the lid (2000 Pa at 0.05 m/s, held 0.05 s), relaxation under full gravity. Grains
// dropped into their pockets at insertion already make a dense bed, so the lid changes the
// solid fraction of the window of window_solid_fraction by less than 0.01 (0.857 with and
// without it; the window holds ≈ 400 disks, one disk changes it by ≈ 0.002) and never lowers
// it by more; with or without it the column ends at rest within half a small grain of its
// height (mean height, PackingReport) and its top within one large diameter.
TEST(Packing, PapersPreparationEndsAtHeightAndAtRest) {
  auto req = coarse_column();
  req.settle.gravity = 0.1;
  req.settle.rest_speed = 2e-4;
  auto loose = column_system<2>(req, 3.75e-5);
  const PackingReport r_loose = pack<2>(loose, req);
  req.compress.enabled = true;
  auto dense = column_system<2>(req, 3.75e-5);
  const PackingReport r_dense = pack<2>(dense, req);
  const double phi_loose = window_solid_fraction(loose, req);
  const double phi_dense = window_solid_fraction(dense, req);
  std::printf("solid fraction: %.4f without, %.4f with compression; %zu vs %zu disks\n", phi_loose,
              phi_dense, loose.size(), dense.size());
  EXPECT_GT(phi_dense, phi_loose - 0.01);
  for (const PackingReport* r : {&r_loose, &r_dense})
    EXPECT_NEAR(r->height, req.height, 0.5 * req.diameters[0]);
  double top = 0, vmax = 0, k = 0, m = 0;
  for (std::size_t i = 0; i < dense.size(); ++i) {
    const auto& p = dense.particles();
    top = std::max(top, p.x[i][1] + p.r[i]);
    vmax = std::max(vmax, norm(p.v[i]));
    k += p.m[i] * norm2(p.v[i]);
    m += p.m[i];
  }
  EXPECT_NEAR(top, req.height, 0.009);
  EXPECT_LT(std::sqrt(k / m), 0.02);  // rms speed: at rest (a few rattlers move faster)
  EXPECT_LT(vmax, 0.15);
  EXPECT_LT(dense.contact_stats().max_overlap_ratio, 0.15);
}

// Whatever the preparation, the column ends at its height: a bed compressed by the lid springs
// back as it relaxes and is trimmed again, until its mean height (its solid over its packing
// fraction and the width) is within half a small grain of H. The report says what was made:
// the grains kept, the packing fraction and the mean contact number of a dense bed of
// overlapping soft disks, the rounds it took.
TEST(Packing, CompressedColumnIsTrimmedBackToItsHeight) {
  auto req = coarse_column();
  req.compress.enabled = true;
  auto sys = column_system<2>(req, 3.75e-5);
  const PackingReport r = pack<2>(sys, req);
  std::printf(
      "compressed: %zu of %zu disks kept, height %.4f m after %d rounds, phi %.3f, Z %.2f\n",
      r.particles, r.inserted, r.height, r.trims, r.packing_fraction, r.mean_contacts);
  EXPECT_EQ(r.particles, sys.size());
  EXPECT_LT(r.particles, r.inserted);
  EXPECT_NEAR(r.height, req.height, 0.5 * req.diameters[0]);
  double h, phi;
  column_height(sys, req, h, phi);
  EXPECT_EQ(h, r.height);
  EXPECT_EQ(phi, r.packing_fraction);
  EXPECT_GT(r.packing_fraction, 0.8);
  EXPECT_LT(r.packing_fraction, 1.0);
  EXPECT_GT(r.mean_contacts, 3.0);
  EXPECT_LT(r.mean_contacts, 6.0);
  EXPECT_GE(r.trims, 1);
  EXPECT_GT(r.steps, 0);
  EXPECT_EQ(sys.time(), 0.0);
}

// The observer sees every phase in order, each beginning once, with the grains' motion.
TEST(Packing, ObserverSeesEachPhaseBegin) {
  auto req = coarse_column();
  req.compress.enabled = true;
  std::vector<std::string> begun;
  double fastest = 0.0;
  req.observer = [&](const PackingStatus& s) {
    if (s.begins) begun.emplace_back(s.phase);
    fastest = std::max(fastest, s.max_speed);
  };
  auto sys = column_system<2>(req, 3.75e-5);
  pack<2>(sys, req);
  ASSERT_GE(begun.size(), 7u);
  EXPECT_EQ(begun[0], "insert");
  EXPECT_EQ(begun[1], "settle");
  EXPECT_EQ(begun[2], "compress");
  EXPECT_EQ(begun[3], "compress (lid held)");
  EXPECT_EQ(begun[4], "relax");  // the compressed bed relaxes before it is measured
  EXPECT_EQ(begun[5], "trim");
  EXPECT_EQ(begun[6], "relax");
  EXPECT_GT(fastest, 0.1);
}

namespace {

/// The packing's view of the ranks for one rank holding the whole bed: every reduction is the
/// value itself. pack() then takes the ranks' code path (insertion by ownership, reductions,
/// the trim level by bisection instead of by sorting).
template <int D>
class OneRank final : public PackingRanks<D> {
 public:
  void cut(const DemSystem<D>&, const std::vector<Vec<D>>& x, const std::vector<double>&) override {
    inserted = x.size();
  }
  bool owns(const Vec<D>&) const override { return true; }
  void adopt(DemSystem<D>&) override {}
  double sum(double v) const override { return v; }
  double max(double v) const override { return v; }
  int size() const override { return 1; }
  void write_state(BinaryWriter& out, const DemSystem<D>& s) const override { s.save_state(out); }
  std::size_t inserted = 0;
};

template <int D>
void expect_same_bed(const DemSystem<D>& a, const DemSystem<D>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.particles().id[i], b.particles().id[i]);
    for (int k = 0; k < D; ++k) ASSERT_EQ(a.particles().x[i][k], b.particles().x[i][k]);
  }
}

}  // namespace

// A packing through PackingRanks on one rank is the plain packing, bit for bit: the column
// (trimmed at levels found by bisection, which ends at the same grain's centre as the sort)
// with and without the lid, and the drum. What the ranks' path decides from its reductions is
// decided from the same numbers.
TEST(Packing, OneRankThroughPackingRanksIsThePlainPacking) {
  auto column = coarse_column();
  auto lid = column;
  lid.compress.enabled = true;
  PackingRequest drum = coarse_drum();
  for (const PackingRequest* req : {&column, &lid, &drum}) {
    auto plain = column_system<2>(*req, 3.75e-5);
    const PackingReport a = pack<2>(plain, *req);
    auto ranked = column_system<2>(*req, 3.75e-5);
    OneRank<2> one;
    const PackingReport b = pack<2>(ranked, *req, &one);
    EXPECT_EQ(one.inserted, a.inserted);
    EXPECT_EQ(a.particles, b.particles);
    EXPECT_EQ(a.trims, b.trims);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.packing_fraction, b.packing_fraction);
    EXPECT_EQ(a.mean_contacts, b.mean_contacts);
    EXPECT_EQ(a.steps, b.steps);
    expect_same_bed(plain, ranked);
  }
}

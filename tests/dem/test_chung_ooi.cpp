// Chung & Ooi (2011) tests 1–4 (3D; 1–2 also 2D) against Hertz theory and the published curves.
#include <gtest/gtest.h>

#include <algorithm>

#include "dem_test_util.hpp"

using namespace granflow;
using namespace granflow::dem;
using namespace granflow::dem::test;

namespace {

struct ImpactResult {
  double peak_force = 0.0, max_overlap = 0.0, contact_time = 0.0;
  double rebound_normal = 0.0;  // normal velocity after (relative, sign as before reversed)
  Vec3 v_after{}, w_after{};
};

/// Two identical particles approaching head-on at ±v along x (no gravity).
template <int D>
ImpactResult sphere_sphere(const Material& m, double r, double v0, double e, double dt_fraction,
                           const std::string& mapping = "exact", bool clamp = true) {
  ContactSettings c;
  c.beta = beta_from_restitution(e, mapping);
  c.clamp_normal_force = clamp;
  // Estimate the contact time to choose dt.
  double mass, inertia;
  mass_and_inertia<D>(r, m.density, 0.05, mass, inertia);
  const double e_star = m.youngs_modulus / (2 * (1 - m.poisson_ratio * m.poisson_ratio));
  const double tc =
      2.87 * std::pow(std::pow(mass / 2, 2) / (r / 2 * e_star * e_star * 2 * v0), 0.2);
  const double dt = tc * dt_fraction;
  auto sys = make_system<D>(m, c, dt);
  sys.add_particle(v<D>(-r - 1e-9, 0), r, 0, v<D>(v0, 0));
  sys.add_particle(v<D>(r + 1e-9, 0), r, 0, v<D>(-v0, 0));
  ImpactResult res;
  bool started = false;
  double t0 = 0;
  for (int k = 0; k < 100000; ++k) {
    sys.step();
    const auto& p = sys.particles();
    const std::size_t a = sys.index_of(0), b = sys.index_of(1);
    const double gap = norm(p.x[a] - p.x[b]) - 2 * r;
    const double f = std::abs(p.f[a][0]);
    if (gap < 0 && !started) {
      started = true;
      t0 = sys.time() - dt;  // linear interpolation would refine this; dt << t_c
    }
    res.peak_force = std::max(res.peak_force, f);
    res.max_overlap = std::max(res.max_overlap, -gap);
    if (started && gap >= 0) {
      res.contact_time = sys.time() - t0;
      res.rebound_normal = (p.v[b][0] - p.v[a][0]) / (2 * v0);
      break;
    }
  }
  return res;
}

/// A particle hitting the rigid floor y = 0 at speed v0 with incidence angle `angle` from the
/// normal (no gravity).
template <int D>
ImpactResult sphere_wall(const Material& m, double r, double v0, double angle, double e, double mu,
                         double dt) {
  ContactSettings c;
  c.beta = beta_from_restitution(e, "exact");
  c.friction = mu;
  auto sys = make_system<D>(m, c, dt);
  sys.set_walls(floor_walls<D>());
  sys.add_particle(v<D>(0, r + 1e-9), r, 0, v<D>(v0 * std::sin(angle), -v0 * std::cos(angle)));
  ImpactResult res;
  bool started = false;
  double t0 = 0;
  for (int k = 0; k < 1000000; ++k) {
    sys.step();
    const auto& p = sys.particles();
    const double gap = p.x[0][1] - r;
    if (gap < 0 && !started) {
      started = true;
      t0 = sys.time() - dt;
    }
    res.peak_force = std::max(res.peak_force, std::abs(p.f[0][1]));
    res.max_overlap = std::max(res.max_overlap, -gap);
    if (started && gap >= 0) {
      res.contact_time = sys.time() - t0;
      res.rebound_normal = p.v[0][1] / (v0 * std::cos(angle));
      res.v_after = Vec3{to3(p.v[0])};
      res.w_after = rot_to3(p.w[0]);
      break;
    }
  }
  return res;
}

struct HertzRow {
  double e_star, r_star, m_star, v, delta_max, f_max, t_c;
};
std::vector<HertzRow> hertz_rows() {
  std::vector<HertzRow> out;
  for (const auto& r : read_csv(GRANFLOW_DATA_DIR "/dem_hertz_analytic_expected_values.csv"))
    out.push_back({r[2], r[3], r[4], r[5], r[6], r[7], r[8]});
  return out;
}

/// The digitised curve's end of contact (column digitised_end_time_s of the Hertz file).
double hertz_rows_end_time_glass() {
  return read_csv(GRANFLOW_DATA_DIR "/dem_hertz_analytic_expected_values.csv")[0][10];
}

}  // namespace

// Test 1, 3D: glass and limestone spheres, ±10 m/s, e = 1. Hertz: peak force, max overlap and
// contact time within 1 % of dem_hertz_analytic_expected_values.csv (dt = t_c / 400; the
// contact start/end are resolved to one step, 0.25 %).
TEST(ChungOoi, Test1SphereSphere3D) {
  const auto rows = hertz_rows();
  const Material mats[2] = {{4.8e10, 0.20, 2800}, {2.0e10, 0.25, 2500}};
  for (int k = 0; k < 2; ++k) {
    const auto res = sphere_sphere<3>(mats[k], 0.010, 10.0, 1.0, 1.0 / 400);
    EXPECT_NEAR(res.peak_force / rows[k].f_max, 1.0, 0.01) << "material " << k;
    EXPECT_NEAR(res.max_overlap / rows[k].delta_max, 1.0, 0.01) << "material " << k;
    EXPECT_NEAR(res.contact_time / rows[k].t_c, 1.0, 0.01) << "material " << k;
    EXPECT_NEAR(res.rebound_normal, 1.0, 1e-3) << "elastic: no energy lost";
  }
}

// Test 1 against the digitised published force–time curve: peak within 1.5 % and the curve's
// end (contact duration) within 1.5 % (the digitisation itself differs from Hertz by < 1 %).
TEST(ChungOoi, Test1PublishedCurve) {
  const auto glass = read_csv(GRANFLOW_DATA_DIR "/dem_chung_ooi_test1_glass_force_time.csv");
  double peak = 0;
  for (const auto& r : glass) peak = std::max(peak, r[1] * 1e3);
  const double end = hertz_rows_end_time_glass();
  const auto res = sphere_sphere<3>({4.8e10, 0.20, 2800}, 0.010, 10.0, 1.0, 1.0 / 400);
  EXPECT_NEAR(res.peak_force / peak, 1.0, 0.015);
  EXPECT_NEAR(res.contact_time / end, 1.0, 0.015);
}

// Test 1 in 2D: disks (rods of L = 0.05 m) with the same contact law; compared with the Hertz
// formulas evaluated with the rods' effective mass (1 %).
TEST(ChungOoi, Test1SphereSphere2D) {
  const Material m{4.8e10, 0.20, 2800};
  const double r = 0.010, v0 = 10.0, vrel = 20.0;
  double mass, inertia;
  mass_and_inertia<2>(r, m.density, 0.05, mass, inertia);
  const double ms = mass / 2, rs = r / 2, es = m.youngs_modulus / (2 * (1 - 0.04));
  const double dmax = std::pow(15 * ms * vrel * vrel / (16 * es * std::sqrt(rs)), 0.4);
  const double fmax = 4.0 / 3.0 * es * std::sqrt(rs) * std::pow(dmax, 1.5);
  const double tc = 2.94328 * dmax / vrel;
  const auto res = sphere_sphere<2>(m, r, v0, 1.0, 1.0 / 400);
  EXPECT_NEAR(res.peak_force / fmax, 1.0, 0.01);
  EXPECT_NEAR(res.max_overlap / dmax, 1.0, 0.01);
  EXPECT_NEAR(res.contact_time / tc, 1.0, 0.01);
}

// Test 2, 3D and 2D: Al and Mg alloy spheres on a rigid plane at 0.2 m/s, e = 1 (1 %).
TEST(ChungOoi, Test2SphereWall) {
  const auto rows = hertz_rows();
  const Material mats[2] = {{7.0e10, 0.30, 2699}, {4.0e10, 0.35, 1800}};
  for (int k = 0; k < 2; ++k) {
    const auto& h = rows[2 + k];
    const auto res = sphere_wall<3>(mats[k], 0.10, 0.2, 0.0, 1.0, 0.0, h.t_c / 400);
    EXPECT_NEAR(res.peak_force / h.f_max, 1.0, 0.01) << "material " << k;
    EXPECT_NEAR(res.max_overlap / h.delta_max, 1.0, 0.01) << "material " << k;
    EXPECT_NEAR(res.contact_time / h.t_c, 1.0, 0.01) << "material " << k;
    // 2D: same law with the rod's mass.
    double mass, inertia;
    mass_and_inertia<2>(0.10, mats[k].density, 0.05, mass, inertia);
    const double es = h.e_star;
    const double dmax = std::pow(15 * mass * 0.04 / (16 * es * std::sqrt(0.10)), 0.4);
    const double fmax = 4.0 / 3.0 * es * std::sqrt(0.10) * std::pow(dmax, 1.5);
    const double tc = 2.94328 * dmax / 0.2;
    const auto r2 = sphere_wall<2>(mats[k], 0.10, 0.2, 0.0, 1.0, 0.0, tc / 400);
    EXPECT_NEAR(r2.peak_force / fmax, 1.0, 0.01) << "2D material " << k;
    EXPECT_NEAR(r2.contact_time / tc, 1.0, 0.01) << "2D material " << k;
  }
}

// Test 3: restitution with the `exact` mapping, Al oxide and cast iron on a rigid plane at
// 3.9 m/s, e = 0.2 … 1.0: recovered e within 1 % of the input.
TEST(ChungOoi, Test3RestitutionExact) {
  const Material mats[2] = {{3.8e11, 0.23, 4000}, {1.0e11, 0.25, 7000}};
  const double tcs[2] = {6.10451e-6, 1.29721e-5};
  for (int k = 0; k < 2; ++k)
    for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      const auto res = sphere_wall<3>(mats[k], 0.0025, 3.9, 0.0, e, 0.0, tcs[k] / 400);
      EXPECT_NEAR(res.rebound_normal / e, 1.0, 0.01) << "material " << k << " e " << e;
    }
}

// Head-on sphere–sphere collisions of the paper's material at 0.5 m/s (dt = t_c/400).
// `exact` (force clamped at zero): within 1 % for e ∈ {0.12, 0.5, 0.9}.
// `liggghts` β with the clamp: the rebound is the one the single-contact ODE predicts for that β
// (hertz_restitution_of_beta, 0.267 for 0.12), within 1 %; without the clamp (LIGGGHTS'
// default limitForce off) the same β gives back e = 0.12 within 2 %. (PHYSICS.md expects
// ≈ 0.11: see docs/dem.md "Restitution"; that figure is not reproduced by the ODE either.)
TEST(ChungOoi, RestitutionMappings) {
  const Material al{5.84e6, 0.3, 2700};
  for (double e : {0.12, 0.5, 0.9}) {
    const auto res = sphere_sphere<3>(al, 0.0015, 0.5, e, 1.0 / 400, "exact");
    EXPECT_NEAR(res.rebound_normal / e, 1.0, 0.01) << "exact e " << e;
  }
  const double predicted = hertz_restitution_of_beta(beta_liggghts(0.12));
  EXPECT_NEAR(predicted, 0.267, 0.002);
  const auto clamped = sphere_sphere<3>(al, 0.0015, 0.5, 0.12, 1.0 / 400, "liggghts");
  EXPECT_NEAR(clamped.rebound_normal / predicted, 1.0, 0.01);
  const auto attractive = sphere_sphere<3>(al, 0.0015, 0.5, 0.12, 1.0 / 400, "liggghts", false);
  EXPECT_NEAR(attractive.rebound_normal / 0.12, 1.0, 0.02);
}

// Test 4: oblique impact of an Al-oxide sphere (R = 2.5 mm, 3.9 m/s, μ = 0.092, e = 0.98) on a
// rigid plane. In gross sliding (incidence >= 30°) the post-collision spin is
// ω' = 5/2 μ (1 + e) v_n / R: within 1 % of it. Against the published (digitised) curve: within
// 5 % of the curve's full scale (610 rad/s) at every incidence, sticking regime included; the
// digitised points themselves scatter by up to 6 rad/s about the sliding formula.
TEST(ChungOoi, Test4ObliqueSpin) {
  const Material m{3.8e11, 0.23, 4000};
  const auto curve =
      read_csv(GRANFLOW_DATA_DIR "/dem_chung_ooi_test4_post_collision_angular_velocity.csv");
  double full_scale = 0;
  for (const auto& row : curve) full_scale = std::max(full_scale, std::abs(row[1]));
  for (const auto& row : curve) {
    const double ang = row[0] * M_PI / 180.0;
    const auto res = sphere_wall<3>(m, 0.0025, 3.9, ang, 0.98, 0.092, 6.10451e-6 / 400);
    const double w = res.w_after[2];  // spin about z for motion along +x on a floor
    if (row[0] >= 29.0) {
      const double sliding = -2.5 * 0.092 * 1.98 * 3.9 * std::cos(ang) / 0.0025;
      EXPECT_NEAR(w / sliding, 1.0, 0.01) << "incidence " << row[0];
    }
    EXPECT_NEAR(w, row[1], 0.05 * full_scale) << "incidence " << row[0] << " deg";
  }
}

// Test 4: rebound angle of the centre velocity (from the normal) for incidence >= 40° (gross
// sliding): within 0.5° of tan θ' = (sin θ − μ(1+e) cos θ) / (e cos θ), and within 3° of the
// published digitised curve (which scatters by up to 2.5° about that formula).
TEST(ChungOoi, Test4ReboundAngle) {
  const Material m{3.8e11, 0.23, 4000};
  const auto curve = read_csv(GRANFLOW_DATA_DIR "/dem_chung_ooi_test4_rebound_angle.csv");
  for (const auto& row : curve) {
    if (row[0] < 39.0) continue;
    const double ang = row[0] * M_PI / 180.0;
    const auto res = sphere_wall<3>(m, 0.0025, 3.9, ang, 0.98, 0.092, 6.10451e-6 / 400);
    const double reb = std::atan2(res.v_after[0], res.v_after[1]) * 180.0 / M_PI;
    const double theory =
        std::atan2(std::sin(ang) - 0.092 * 1.98 * std::cos(ang), 0.98 * std::cos(ang)) * 180.0 /
        M_PI;
    EXPECT_NEAR(reb, theory, 0.5) << "incidence " << row[0];
    EXPECT_NEAR(reb, row[1], 3.0) << "incidence " << row[0];
  }
}

// Linear spring–dashpot alternative: contact time π/√(k_n/m* − (γ/2m*)²) within 1 % and, with
// attraction allowed, rebound e within 1 % (the linear-spring β formula is exact for it);
// with the clamp the rebound is higher than e (no pull-back at the end of the contact).
TEST(LinearLaw, ContactTimeAndRestitution) {
  const Material m{1e8, 0.3, 2500};
  const double r = 0.005, v0 = 0.5, e = 0.5, kn = 2e4;
  for (bool clamp : {false, true}) {
    ContactSettings c;
    c.beta = beta_liggghts(e);
    c.linear_stiffness = kn;
    c.clamp_normal_force = clamp;
    double mass, inertia;
    mass_and_inertia<3>(r, m.density, 0, mass, inertia);
    const double ms = mass / 2;
    const double gamma = -2 * c.beta * std::sqrt(kn * ms);
    const double tc = M_PI / std::sqrt(kn / ms - std::pow(gamma / (2 * ms), 2));
    auto sys = make_system<3>(m, c, tc / 2000, {kInf, 0, 0}, NormalModel::Linear);
    sys.add_particle(v<3>(-r - 1e-9, 0), r, 0, v<3>(v0, 0));
    sys.add_particle(v<3>(r + 1e-9, 0), r, 0, v<3>(-v0, 0));
    double t_in = -1, t_out = -1;
    for (int k = 0; k < 10000 && t_out < 0; ++k) {
      sys.step();
      const double gap = norm(sys.particles().x[0] - sys.particles().x[1]) - 2 * r;
      if (gap < 0 && t_in < 0) t_in = sys.time();
      if (gap >= 0 && t_in >= 0) t_out = sys.time();
    }
    const double rebound = (sys.particles().v[1][0] - sys.particles().v[0][0]) / (2 * v0);
    if (!clamp) {
      EXPECT_NEAR((t_out - t_in) / tc, 1.0, 0.01);
      EXPECT_NEAR(rebound / e, 1.0, 0.01);
    } else {
      EXPECT_GT(rebound, e * 1.01);
    }
  }
}

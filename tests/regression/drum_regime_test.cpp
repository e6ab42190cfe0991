// The drum's flow regime end to end (docs/measures.md "Flow regime"): coarse drums at the
// paper's Froude number and far above it, the regime across a restart, both methods; and the
// single grain on the wall against its analytic bound Fr >= √(1 + μ²)/μ.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "../support/run_granflow.hpp"
#include "granflow/dem/dem_system.hpp"
#include "granflow/dem/restitution.hpp"

namespace granflow::test {
namespace {

namespace fs = std::filesystem;

// 3× the paper's diameters (about 340 rods), the time step that allows.
const std::string kCoarseDem =
    case_file("drum_dem.toml") + " --set dem.diameter_scale=3 --set dem.time_step=4e-5";
// Fr = ω² R / g = 4.5 at R = 0.125 m: ω = √(4.5 · 9.81 / 0.125) = 18.79 rad/s.
const std::string kFast = " --set drum.angular_velocity=18.85";

nlohmann::json summary_of(const fs::path& run) {
  const auto j = nlohmann::json::parse(read_file(run / "summary.json"), nullptr, false);
  return j.is_object() ? j : nlohmann::json{};
}

nlohmann::json run_case(const std::string& name, const std::string& args) {
  const fs::path dir = fresh_dir(name);
  const auto r = granflow("run " + args + " --quiet --threads 1 --out " + (dir / "run").string());
  EXPECT_EQ(r.code, 0) << r.output;
  return summary_of(dir / "run");
}

std::string regime(const nlohmann::json& s) {
  return s.contains("measures") && s["measures"].contains("regime")
             ? s["measures"]["regime"].get<std::string>()
             : std::string("(missing)");
}

bool is_null(const nlohmann::json& s, const char* key) {
  return s.contains("measures") && s["measures"].contains(key) && s["measures"][key].is_null();
}

// Fr = 0.5: the bed turns with the drum and flows down its free surface (DEM and SPH alike);
// whichever of the surface regimes the criteria pick, it has a surface with an angle.
void expect_free_surface(const nlohmann::json& s) {
  const std::string r = regime(s);
  EXPECT_TRUE(r == "rolling" || r == "cascading" || r == "cataracting")
      << r << ": " << s["measures"].value("regime_note", "");
  ASSERT_TRUE(s["measures"]["dynamic_angle_deg"].is_number());
  EXPECT_GT(s["measures"]["dynamic_angle_deg"].get<double>(), 5.0);
  EXPECT_LT(s["measures"]["wall_coverage"].get<double>(), 0.9);
}

TEST(DrumRegime, DemAtThePapersSpeedHasAFreeSurface) {
  expect_free_surface(run_case("regime_dem_slow", kCoarseDem + " --set case.end_time=2"));
}

TEST(DrumRegime, SphAtThePapersSpeedHasAFreeSurface) {
  expect_free_surface(run_case("regime_sph_slow", case_file("drum_sph.toml") +
                                                      " --set sph.drum_particles=400"
                                                      " --set case.end_time=2"));
}

TEST(DrumRegime, FastDemDrumCentrifugesAndReportsNoAngle) {
  const auto s = run_case("regime_dem_fast", kCoarseDem + kFast + " --set case.end_time=1.5");
  EXPECT_EQ(regime(s), "centrifuging") << s["measures"].value("regime_note", "");
  EXPECT_NE(s["measures"].value("regime_note", "").find("no free surface"), std::string::npos);
  for (const char* k : {"dynamic_angle_deg", "surface_tilt_deg", "surface_std_m", "area_m2"})
    EXPECT_TRUE(is_null(s, k)) << k << " = " << s["measures"][k];
  EXPECT_GE(s["measures"]["wall_band_fraction"].get<double>(), 0.9);
}

TEST(DrumRegime, RegimeSurvivesARestart) {
  // The regime comes from every analysed frame's indicators; they travel in the checkpoint, so
  // a run stopped half way and restarted names the same regime with the same numbers.
  const fs::path root = fresh_dir("regime_restart");
  const std::string args = kCoarseDem + kFast + " --set case.end_time=2 --quiet --threads 1";
  ASSERT_EQ(granflow("run " + args + " --out " + (root / "straight").string()).code, 0);
  ASSERT_EQ(granflow("run " + args + " --out " + (root / "split").string() + " --stop-at 1").code,
            1);
  const auto resumed = granflow("run --restart " + (root / "split").string() + " --quiet");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  const auto a = summary_of(root / "straight"), b = summary_of(root / "split");
  EXPECT_EQ(regime(a), "centrifuging");
  EXPECT_EQ(regime(a), regime(b));
  EXPECT_EQ(a["measures"].dump(), b["measures"].dump());
}

// ---------------------------------------------------------------------------------------------
// One disk on the drum's wall, the drum spun up from rest. Held by friction in co-rotation at
// angle α from the bottom it needs a tangential force m g sin α against a normal force
// m (ω² ρ + g cos α), ρ = R − r the radius of its centre's path; it stays in co-rotation all
// round iff sin α − μ cos α <= μ Fr for all α, Fr = ω² ρ / g, i.e. iff Fr >= max_α(sin α −
// μ cos α)/μ = √(1 + μ²)/μ (the maximum at α = 90° + atan μ). Below it the disk slips past
// that angle; its momentum may still carry it over the top (it does down to about 0.8 of the
// bound here), so the bound is sufficient for being carried over, not necessary. A disk that can
// roll is held against rolling only by its rolling resistance (a torque μ_r r N against the
// friction's torque F r), so the bound takes μ_r in place of μ when μ_r < μ; with rolling blocked
// (μ_r >= μ) it is the sliding bound with μ_w.

struct GrainRun {
  double revolutions = 0.0;  // about the drum's axis
  double departure = 0.0;    // max over the run of |v_θ − ω ρ|/(ω ρ)
};

/// One disk started at the bottom in co-rotation with the drum (the state the bound is
/// about: a grain at rest on a wall already turning slides instead, and swings about
/// tan α = μ without catching up), followed for `seconds`.
GrainRun single_grain(double froude, double mu_w, double mu_r, double seconds) {
  using namespace granflow::dem;
  constexpr double kRadius = 0.125, r = 0.0015, g = 9.81;
  const double rho = kRadius - r, omega = std::sqrt(froude * g / rho);
  DemSettings<2> s;
  s.time_step = 1.25e-5;  // the paper's, for its 3 mm rods
  s.gravity = {0.0, -g};
  s.skin = 0.5 * r;
  s.threads = 1;
  DemSystem<2> sys(s);
  const Material al{5.84e6, 0.3, 2700};
  sys.add_material(al);
  ContactSettings c;
  c.friction = mu_w;
  c.rolling_friction = mu_r;
  c.beta = beta_from_restitution(0.12, "exact");
  sys.set_pair_settings(0, 0, c);
  sys.set_wall_settings(0, al, c);
  WallSet<2> w;
  DrumWall d;
  d.present = true;
  d.radius = kRadius;
  d.omega = omega;
  w.set_drum(d);
  sys.set_walls(w);
  // Co-rotation: centre velocity ω ẑ × x = (ω ρ, 0), spin ω; resting on the wall.
  sys.add_particle({0.0, -rho}, r, 0, {omega * rho, 0.0}, omega);
  GrainRun out;
  double last = std::atan2(-rho, 0.0);
  const auto steps = static_cast<long>(seconds / s.time_step);
  for (long k = 0; k < steps; ++k) {
    sys.step();
    const auto& x = sys.particles().x[0];
    const auto& v = sys.particles().v[0];
    const double a = std::atan2(x[1], x[0]);
    double da = a - last;
    if (da > std::numbers::pi) da -= 2 * std::numbers::pi;
    if (da < -std::numbers::pi) da += 2 * std::numbers::pi;
    out.revolutions += da / (2 * std::numbers::pi);
    last = a;
    const double vt = (x[0] * v[1] - x[1] * v[0]) / std::hypot(x[0], x[1]);
    out.departure = std::max(out.departure, std::abs(vt - omega * rho) / (omega * rho));
  }
  return out;
}

double bound(double mu) {
  return std::sqrt(1 + mu * mu) / mu;
}

// The bound says when co-rotation holds all round. At ±10 % of it (margin for the contact's
// compliance and damping, which the rigid-body bound leaves out) the disk must stay within
// 1 % of co-rotation for two turns, or leave it by more (the Mindlin spring's elastic creep
// is far below 1 %; slipping or rolling off is a few per cent or more).
constexpr double kHeld = 0.01;

TEST(SingleGrain, SlidingDiskIsHeldAllRoundOnlyAboveTheBound) {
  // μ_w = 0.4 with rolling blocked (μ_r = 1 >= μ_w): Fr_c = √1.16/0.4 = 2.693.
  const double fc = bound(0.4);
  const GrainRun above = single_grain(1.1 * fc, 0.4, 1.0, 1.0);
  EXPECT_LT(above.departure, kHeld);
  EXPECT_GT(above.revolutions, 2.0);
  EXPECT_GT(single_grain(0.9 * fc, 0.4, 1.0, 1.0).departure, kHeld);
}

TEST(SingleGrain, RollingDiskIsHeldOnlyByItsRollingResistance) {
  // Fr = 4.5 (where the bed centrifuges) is above the sliding bound 2.69 of μ_w = 0.4: with
  // rolling blocked the disk is held. Free to roll with the paper's μ_r = 0.05 it is held
  // against rolling by the rolling resistance alone, whose bound √(1 + 0.05²)/0.05 = 20.0 is
  // far above: it leaves co-rotation.
  EXPECT_LT(single_grain(4.5, 0.4, 1.0, 0.5).departure, kHeld);
  EXPECT_GT(single_grain(4.5, 0.4, 0.05, 0.5).departure, kHeld);
}

}  // namespace
}  // namespace granflow::test

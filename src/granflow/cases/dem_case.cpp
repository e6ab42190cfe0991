// The DEM side of the paper's two cases (PHYSICS.md §3): keys, validation, walls, packing
// (cached), the time-step guard, and the DemSimulation handed to the run driver.
#include "granflow/cases/dem_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>

#include "granflow/core/binary_io.hpp"
#include "granflow/core/error.hpp"
#include "granflow/core/progress.hpp"
#include "granflow/dem/dem_simulation.hpp"
#include "granflow/dem/packing.hpp"
#include "granflow/dem/restitution.hpp"
#include "granflow/dem/state_on_disk.hpp"
#include "granflow/dem/static_overlap.hpp"
#include "granflow/io/atomic_file.hpp"

namespace granflow {

ParameterTable dem_parameters() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  return {
      list_param("dem.diameters", "[0.0016, 0.003]", "m", 0, inf,
                 "Particle diameters of the mixture (before dem.diameter_scale)", true),
      list_param("dem.mass_fractions", "[0.6, 0.4]", "-", 0, 1,
                 "Mass fraction of each diameter (same length as dem.diameters, sum 1)", true),
      real_param("dem.diameter_scale", 1.0, "-", 0, 100,
                 "Resolution: multiplies every diameter (e.g. 3 for a coarse test)", true),
      real_param("dem.rod_length", 0.05, "m", 0, inf,
                 "2D: disks are rods of this length; 3D: the length of paper_rod and "
                 "circular_rod grains (all of them)",
                 true),
      string_param("dem.shape", "sphere", {"sphere", "paper_rod", "circular_rod", "superquadric"},
                   "Grain shape (docs/dem.md Shaped grains): sphere (2D: disk); paper_rod, the "
                   "paper's superquadric read literally, n1 = 2, n2 = 20, a = b = d/2, "
                   "c = dem.rod_length/2, axis along z (2D: its section, a rounded square of "
                   "blockiness 20 and side d); circular_rod, n2 = 2, n1 = 20 (2D: the disk); "
                   "superquadric, dem.superquadric.* (2D: its x–y section)"),
      real_param("dem.superquadric.blockiness", 2.0, "-", 2, 64,
                 "dem.shape = superquadric: blockiness n2 of the x–y section (2: ellipse, 20: "
                 "nearly a rectangle)"),
      real_param("dem.superquadric.axis_ratio", 1.0, "-", 0, 1,
                 "dem.shape = superquadric: b/a of the section (a: the grain's radius d/2)", true),
      real_param("dem.superquadric.blockiness_z", 2.0, "-", 2, 64,
                 "dem.shape = superquadric, 3D: blockiness n1 of the profile along z"),
      real_param("dem.superquadric.length_ratio", 1.0, "-", 0, inf,
                 "dem.shape = superquadric, 3D: c/a, the half-axis along z over the radius", true),
      string_param(
          "dem.superquadric.contact_radius", "equivalent", {"equivalent", "mean_curvature"},
          "Shaped grains: each grain's R in the Hertz and rolling laws, R* = R_i R_j / "
          "(R_i + R_j) (walls: R_i): equivalent, the area- (2D) or volume-equivalent (3D) "
          "radius; mean_curvature, 1/κ with κ the mean curvature of the grain's surface at "
          "its contact point, clamped to 1/10 to 10 times the equivalent radius (docs/dem.md "
          "The contact radius)"),
      real_param("dem.time_step", 1.25e-5, "s", 0, 1, "Time step Δt", true),
      bool_param("dem.accept_time_step", false,
                 "Run even if Δt exceeds the safe fraction of the Rayleigh / contact time"),
      real_param("dem.friction", 0.4, "-", 0, inf, "Sliding friction μ_s between particles"),
      real_param("dem.rolling_friction", 0.05, "-", 0, inf, "EPSD rolling friction μ_r"),
      real_param("dem.rolling_damping", 0.3, "-", 0, inf, "EPSD rolling damping ratio η_r"),
      real_param("dem.restitution", 0.12, "-", 0, 1, "Normal restitution coefficient e", true),
      string_param("dem.normal_model", "hertz", dem::normal_law_names(),
                   "Normal law: " + dem::normal_law_labels()),
      string_param("dem.damping_mapping", "exact", {"exact", "liggghts"},
                   "e → damping: exact for clamped Hertz, or LIGGGHTS' formula (docs/dem.md)"),
      bool_param("dem.clamp_normal_force", true,
                 "Clamp the normal force at zero (no attraction); false = LIGGGHTS' default"),
      real_param("dem.linear_stiffness", 0.0, "N/m", 0, inf,
                 "Linear law k_n (0: same contact time as Hertz at the representative speed)"),
      real_param("dem.wall_friction", -1.0, "-", -1, inf,
                 "μ_s with walls (negative: same as dem.friction)"),
      real_param("dem.wall_rolling_friction", -1.0, "-", -1, inf,
                 "μ_r with walls (negative: same as dem.rolling_friction)"),
      real_param("dem.wall_youngs_modulus", 0.0, "Pa", 0, inf,
                 "Walls' Young's modulus (0: same as material.youngs_modulus)"),
      real_param("dem.wall_poisson_ratio", -1.0, "-", -1, 0.5,
                 "Walls' Poisson ratio (negative: same as material.poisson_ratio)", false, true),
      real_param("dem.skin", 0.0, "m", 0, inf,
                 "Verlet-list skin (0: 0.25 × the smallest scaled diameter)"),
      string_param("dem.neighbor_list", "half", {"half", "full"},
                   "half: each pair once; full: both rows (bit-identical across thread counts)"),
      int_param("dem.parallel_min_particles", 2000, 0, 1000000000,
                "Below this many particles the DEM step runs on one thread (shaped grains: a "
                "thirtieth of it; 0: always threaded)"),
      int_param("dem.reorder_interval", 10, 0, 1000000,
                "Reorder particles by cell every this many list rebuilds (0: never)"),
      real_param("dem.slab_thickness", 0.0, "m", 0, inf,
                 "3D: thickness of the slab in z (0: 5 × the largest scaled diameter)"),
      bool_param("dem.periodic_x", false,
                 "Periodic in x (refused where the case has walls across x: both cases do)"),
      bool_param("dem.periodic_y", false,
                 "Periodic in y (refused where the case has walls across y: both cases do)"),
      bool_param("dem.periodic_z", false,
                 "3D: periodic across the slab thickness instead of walls at z = 0 and "
                 "dem.slab_thickness (needs a thickness >= 2 × (largest diameter + skin))"),
      bool_param("dem.accept_overlap", false,
                 "Run even where the estimated static overlap exceeds dem.max_overlap "
                 "(docs/dem.md Grain stiffness)"),
      real_param("dem.max_overlap", 0.4, "-", 0, 1,
                 "Health: overlap / smaller diameter beyond which the run has failed", true),
      string_param("dem.packing.procedure", "fast", {"fast", "paper"},
                   "fast: settle under dem.packing.settle_gravity, lid if dem.packing.compress, "
                   "relax until at rest; paper: settle under g* = 0.1 m/s^2, compress with the "
                   "lid, relax 0.1 s (docs/dem.md Packing); both trim until the column's height"),
      real_param("dem.packing.time_step", 0.0, "s", 0, 1,
                 "Packing time step (0: the guard's limit min(0.2 T_R, t_c/20), whatever "
                 "dem.time_step is)"),
      real_param("dem.packing.settle_gravity", 9.81, "m/s^2", 0, inf,
                 "Gravity while settling the packing (procedure fast; paper: 0.1)", true),
      real_param("dem.packing.settle_damping", 10.0, "1/s", 0, inf,
                 "Global drag while settling (a preparation aid, off during the run)"),
      real_param("dem.packing.settle_time", 1.0, "s", 0, inf,
                 "Longest settling time before trimming", true),
      real_param("dem.packing.rest_speed", 0.02, "m/s", 0, inf,
                 "At rest when the rms speed sqrt(2 K / M) is below this (settling under g*: "
                 "times g* / 9.81 m/s^2)",
                 true),
      bool_param("dem.packing.compress", false,
                 "Compress the settled bed with a lid before trimming (procedure fast; paper: "
                 "always)"),
      real_param("dem.packing.compress_pressure", 2000.0, "Pa", 0, inf,
                 "Lid pressure that ends the compression (2000 Pa ≈ the weight of the 0.1 m "
                 "column per area)",
                 true),
      real_param("dem.packing.compress_speed", 0.05, "m/s", 0, inf, "Lid speed while compressing",
                 true),
      real_param("dem.packing.compress_hold_time", 0.05, "s", 0, inf,
                 "Time the lid is held at the target pressure before it is removed"),
      real_param("dem.packing.relax_time", 0.1, "s", 0, inf,
                 "Relaxation under full gravity after each trim: fast, until at rest, at most "
                 "this; paper: this long (the paper: 0.1 s)"),
      real_param("dem.packing.overfill", 1.15, "-", 1, 10,
                 "Particles inserted / estimated particles needed (the excess is trimmed)"),
      real_param("dem.packing.friction", 0.4, "-", 0, inf,
                 "μ_s while packing (fixed, so a study sweeping dem.friction packs once)"),
      real_param("dem.packing.rolling_friction", 0.05, "-", 0, inf, "μ_r while packing"),
      real_param("dem.packing.restitution", 0.12, "-", 0, 1, "e while packing", true),
  };
}

namespace {

using dem::ContactSettings;
using dem::DemSettings;
using dem::DemSystem;

// Dense random packings of the case's grains (2D polydisperse disks, 3D spheres): the largest
// weight a bed puts on its bottom grains.
constexpr double kDensePacking2d = 0.84;
constexpr double kDensePacking3d = 0.64;
// Overlap at rest above which the grains count as soft: the flow depends on E (docs/dem.md).
constexpr double kSoftGrainOverlap = 0.05;
using dem::Material;

/// Everything read from the Config, validated.
struct DemInputs {
  bool drum = false;
  std::vector<double> diameters, fractions;
  double d_min = 0, d_max = 0;
  double thickness = 0.0;   // 3D slab
  bool periodic_z = false;  // 3D slab periodic across its thickness
  double skin = 0.0;
  Material material, wall_material;
  ContactSettings run_pp, run_wall, pack_pp, pack_wall;
  double impact_speed = 0;
  double rayleigh_time = 0, contact_time = 0;
  bool shaped = false;                                           // 2D sections, 3D superquadrics
  dem::Superellipse section = dem::Superellipse::make(1, 1, 2);  // 2D: for a grain of radius 1
  dem::Superquadric grain = dem::Superquadric::make(1, 1, 1, 2, 2);  // 3D: radius 1
  double grain_half_length = 0.0;  // 3D rods: c of every grain (0: c scales with the radius)
  dem::ContactRadius contact_radius = dem::ContactRadius::Equivalent;  // shaped grains
};

/// The grain shape of dem.shape (docs/dem.md Shaped grains): in 2D the section of the rod, in
/// 3D the superquadric.
void read_shape(const Config& cfg, int dim, DemInputs& in) {
  const std::string& shape = cfg.string("dem.shape");
  // For a disk or a sphere 1/κ is the radius: the option changes nothing there.
  if (cfg.string("dem.superquadric.contact_radius") == "mean_curvature")
    in.contact_radius = dem::ContactRadius::MeanCurvature;
  if (shape == "sphere") return;
  if (dim == 2 && shape == "circular_rod") return;  // the disk: its section is a circle
  if (dim == 3) {
    if (shape == "paper_rod" || shape == "circular_rod") {
      // PHYSICS.md Shaped grains: n2 shapes the x–y section, n1 the profile along the axis z.
      const bool paper = shape == "paper_rod";
      in.grain = dem::Superquadric::make(1, 1, 1, paper ? 2.0 : 20.0, paper ? 20.0 : 2.0);
      in.grain_half_length = 0.5 * cfg.real("dem.rod_length");
    } else {
      const double n1 = cfg.real("dem.superquadric.blockiness_z");
      const double n2 = cfg.real("dem.superquadric.blockiness");
      const double b = cfg.real("dem.superquadric.axis_ratio");
      const double c = cfg.real("dem.superquadric.length_ratio");
      if (n1 == 2.0 && n2 == 2.0 && b == 1.0 && c == 1.0) return;  // the sphere itself
      in.grain = dem::Superquadric::make(1, b, c, n1, n2);
    }
  }
  if (cfg.string("dem.neighbor_list") == "full")
    cfg.fail("dem.neighbor_list",
             "full lists need a contact exactly antisymmetric in its two grains, which the "
             "shaped grains' Newton solve is only to round-off; allowed with dem.shape = " +
                 shape + ": half");
  in.shaped = true;
  if (dim == 3) return;
  if (shape == "paper_rod") {
    in.section = dem::Superellipse::make(1.0, 1.0, 20.0);
  } else {
    const double n = cfg.real("dem.superquadric.blockiness");
    const double ratio = cfg.real("dem.superquadric.axis_ratio");
    if (n == 2.0 && ratio == 1.0) {
      in.shaped = false;  // the circle: exactly the disk
      return;
    }
    in.section = dem::Superellipse::make(1.0, ratio, n);
  }
}

double rayleigh_time(double r, const Material& m) {
  // PHYSICS.md §1 Time step: T_R = πR√(ρ/G)/(0.1631ν + 0.8766).
  const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * r * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
}

DemInputs read_inputs(const Config& cfg, int dim) {
  DemInputs in;
  in.drum = cfg.string("case.type") == "drum";
  const double scale = cfg.real("dem.diameter_scale");
  in.diameters = cfg.reals("dem.diameters");
  in.fractions = cfg.reals("dem.mass_fractions");
  if (in.diameters.empty()) cfg.fail("dem.diameters", "needs at least one diameter");
  if (in.fractions.size() != in.diameters.size())
    cfg.fail("dem.mass_fractions",
             fmt::format("has {} entries but dem.diameters has {}; give one fraction per diameter",
                         in.fractions.size(), in.diameters.size()));
  const double sum = std::accumulate(in.fractions.begin(), in.fractions.end(), 0.0);
  if (std::abs(sum - 1.0) > 1e-6)
    cfg.fail("dem.mass_fractions", fmt::format("sums to {:.8g}; the fractions must sum to 1", sum));
  for (double& d : in.diameters) d *= scale;
  in.d_min = *std::min_element(in.diameters.begin(), in.diameters.end());
  in.d_max = *std::max_element(in.diameters.begin(), in.diameters.end());
  if (in.diameters.size() > 250) cfg.fail("dem.diameters", "at most 250 diameters");

  if (in.drum) {
    const double r = cfg.real("drum.radius");
    if (in.d_max >= 0.5 * r)
      cfg.fail(
          "dem.diameter_scale",
          fmt::format("the largest particle ({:.4g} m) is too large for drum.radius = {:.4g} m",
                      in.d_max, r));
    // Fill level must hold at least two rows of the largest particle.
    const double f = cfg.real("drum.fill_fraction");
    const double seg_h = 2.0 * in.d_max;
    const double h = -r + seg_h;
    const double seg_area = r * r * std::acos(-h / r) + h * std::sqrt(r * r - h * h);
    if (f * M_PI * r * r < seg_area)
      cfg.fail(
          "drum.fill_fraction",
          fmt::format("fills less than two rows of the largest particle ({:.4g} m)", in.d_max));
  } else {
    const double w = cfg.real("column.width"), h = cfg.real("column.height");
    if (in.d_max * 3.0 > std::min(w, h))
      cfg.fail("dem.diameter_scale",
               fmt::format("the largest particle ({:.4g} m) needs a column at least 3 diameters "
                           "wide and high (column.width = {:.4g}, column.height = {:.4g})",
                           in.d_max, w, h));
    if (cfg.real("column.floor_length") <= w)
      cfg.fail("column.floor_length", "must be longer than column.width");
  }
  in.skin = cfg.real("dem.skin") > 0.0 ? cfg.real("dem.skin") : 0.25 * in.d_min;
  read_shape(cfg, dim, in);
  // Periodic axes: never across a wall of the case.
  const char* walls_x = in.drum ? "the drum wall" : "back_wall (x = 0), end_wall and gate";
  const char* walls_y = in.drum ? "the drum wall" : "the floor (y = 0)";
  if (cfg.boolean("dem.periodic_x"))
    cfg.fail("dem.periodic_x", fmt::format("the {} case has walls across x ({}); a walled axis "
                                           "cannot also be periodic; allowed: false",
                                           cfg.string("case.type"), walls_x));
  if (cfg.boolean("dem.periodic_y"))
    cfg.fail("dem.periodic_y", fmt::format("the {} case has walls across y ({}); a walled axis "
                                           "cannot also be periodic; allowed: false",
                                           cfg.string("case.type"), walls_y));
  in.periodic_z = cfg.boolean("dem.periodic_z");
  if (in.periodic_z && dim != 3)
    cfg.fail("dem.periodic_z", "a 2D case has no z axis; allowed: false, or case.dimension = 3");
  if (dim == 3) {
    const double rod = 2.0 * in.grain_half_length;  // 3D rods: their length (else 0)
    in.thickness = cfg.real("dem.slab_thickness");
    if (in.thickness == 0.0) in.thickness = rod > 0.0 ? rod : 5.0 * in.d_max;
    if (in.thickness < 1.2 * in.d_max)
      cfg.fail("dem.slab_thickness",
               fmt::format("is thinner than 1.2 × the largest particle ({:.4g} m)", in.d_max));
    if (in.thickness < rod)
      cfg.fail("dem.slab_thickness",
               fmt::format("is thinner than the rods (dem.rod_length = {:.4g} m), which lie across "
                           "the slab; allowed: a thickness >= {:.4g} m, or 0 (the rod length)",
                           rod, rod));
    // The largest bounding diameter (a sphere's diameter).
    const double reach_d =
        !in.shaped  ? in.d_max
        : rod > 0.0 ? std::max(in.d_max * dem::Superellipse::make(1, 1, in.grain.n2).rb, rod)
                    : in.d_max * in.grain.rb;
    const double need = 2.0 * (reach_d + in.skin);
    if (in.periodic_z && in.thickness < need)
      cfg.fail("dem.slab_thickness",
               fmt::format("gives a periodic length of {:.4g} m in z (dem.periodic_z = true), "
                           "shorter than 2 × (largest diameter {:.4g} m + skin {:.4g} m) = {:.4g} "
                           "m; allowed: a thickness >= {:.4g} m, or dem.periodic_z = false",
                           in.thickness, reach_d, in.skin, need, need));
  }

  in.material = {cfg.real("material.youngs_modulus"), cfg.real("material.poisson_ratio"),
                 cfg.real("material.solid_density")};
  in.wall_material = in.material;
  if (cfg.real("dem.wall_youngs_modulus") > 0.0)
    in.wall_material.youngs_modulus = cfg.real("dem.wall_youngs_modulus");
  if (cfg.real("dem.wall_poisson_ratio") >= 0.0)
    in.wall_material.poisson_ratio = cfg.real("dem.wall_poisson_ratio");

  const std::string& mapping = cfg.string("dem.damping_mapping");
  const bool linear = cfg.string("dem.normal_model") == "linear";
  // Linear law: the linear-spring relation is exact for it (without the clamp).
  auto beta = [&](double e) {
    return linear ? dem::beta_liggghts(e) : dem::beta_from_restitution(e, mapping);
  };
  const double g = 9.81;
  const double height = in.drum ? 2.0 * cfg.real("drum.radius") : cfg.real("column.height");
  in.impact_speed = std::sqrt(2.0 * g * height);
  // Representative contact: two of the smallest particles (shortest contact time).
  double m, inertia;
  if (dim == 2)
    dem::mass_and_inertia<2>(0.5 * in.d_min, in.material.density, cfg.real("dem.rod_length"), m,
                             inertia);
  else
    dem::mass_and_inertia<3>(0.5 * in.d_min, in.material.density, 0.0, m, inertia);
  double r_eff = 0.25 * in.d_min;
  // Shaped grains: the section's mass and R* of the area-equivalent radius, and the contact
  // time shortened by how much faster a grain turns about a contact at its bounding radius than
  // a disk does about its rim: √((I / m r_b²) / (1/2)), at most 1.
  double turn_factor = 1.0;
  if (in.shaped && dim == 2) {
    const dem::Superellipse sec = in.section.scaled(0.5 * in.d_min);
    dem::section_mass_and_inertia(sec, in.material.density, cfg.real("dem.rod_length"), m, inertia);
    r_eff = 0.5 * sec.equivalent_radius();
    turn_factor = std::min(1.0, std::sqrt(inertia / (m * sec.rb * sec.rb) / 0.5));
  } else if (in.shaped) {
    // 3D: the grain's mass ρV and R* of the volume-equivalent radius, and, as in 2D, the contact
    // time shortened by how much faster the grain turns about a contact at its farthest point
    // from an axis than a sphere about its surface: √((I_k / m ρ_k²) / (2/5)) for the body axis
    // k where that is least (ρ_k = the bounding radius, or the corner of the bounding box in
    // the plane normal to k if nearer), at most 1.
    dem::DemSettings<3> s3;
    s3.shaped = true;
    s3.grain = in.grain;
    s3.grain_half_length = in.grain_half_length;
    const dem::DemSystem<3> probe(s3);
    const dem::Superquadric g = probe.grain_shape(0.5 * in.d_min);
    m = in.material.density * g.volume();
    r_eff = 0.5 * probe.equivalent_radius(0.5 * in.d_min);
    const Vec3 ip = g.principal_inertia(in.material.density);
    const double lever[3] = {std::min(g.rb, std::hypot(g.b, g.c)),
                             std::min(g.rb, std::hypot(g.a, g.c)),
                             std::min(g.rb, std::hypot(g.a, g.b))};
    for (int k = 0; k < 3; ++k)
      turn_factor = std::min(turn_factor, std::sqrt(ip[k] / (m * lever[k] * lever[k]) / 0.4));
  }
  // With the mean-curvature radius a grain's R may be up to kCurvatureRadiusRange times its
  // equivalent one: the contact time of the stiffest such contact.
  if (in.shaped && in.contact_radius == dem::ContactRadius::MeanCurvature)
    r_eff *= dem::kCurvatureRadiusRange;
  const double m_eff = 0.5 * m;
  const double e_star = in.material.youngs_modulus /
                        (2.0 * (1.0 - in.material.poisson_ratio * in.material.poisson_ratio));
  // Hertz contact time (elastic): t_c = 2.87 (m*² / (R* E*² v))^{1/5}.
  const double tc_hertz =
      2.87 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * in.impact_speed), 0.2);
  double kn_linear = cfg.real("dem.linear_stiffness");
  if (linear && kn_linear == 0.0) kn_linear = m_eff * (M_PI / tc_hertz) * (M_PI / tc_hertz);
  in.contact_time = (linear ? M_PI * std::sqrt(m_eff / kn_linear) : tc_hertz) * turn_factor;
  in.rayleigh_time = rayleigh_time(0.5 * in.d_min, in.material);

  const double mu = cfg.real("dem.friction"), mur = cfg.real("dem.rolling_friction");
  const double eta = cfg.real("dem.rolling_damping");
  const double e = cfg.real("dem.restitution");
  in.run_pp = {mu, mur, eta, beta(e), kn_linear};
  in.run_wall = in.run_pp;  // (clamp set below for both)
  if (cfg.real("dem.wall_friction") >= 0.0) in.run_wall.friction = cfg.real("dem.wall_friction");
  if (cfg.real("dem.wall_rolling_friction") >= 0.0)
    in.run_wall.rolling_friction = cfg.real("dem.wall_rolling_friction");
  in.pack_pp = {cfg.real("dem.packing.friction"), cfg.real("dem.packing.rolling_friction"), eta,
                beta(cfg.real("dem.packing.restitution")), kn_linear};
  in.run_pp.clamp_normal_force = in.run_wall.clamp_normal_force =
      cfg.boolean("dem.clamp_normal_force");
  in.pack_pp.clamp_normal_force = in.run_pp.clamp_normal_force;
  in.pack_wall = in.pack_pp;
  return in;
}

template <int D>
PlaneWall<D> plane(std::string name, Vec<D> point, Vec<D> normal, std::vector<Vec<D>> outline,
                   double removal = std::numeric_limits<double>::infinity()) {
  PlaneWall<D> p;
  p.name = std::move(name);
  p.point = point;
  p.normal = normal;
  p.outline = std::move(outline);
  p.removal_time = removal;
  return p;
}

template <int D>
Vec<D> vec(double x, double y, double z = 0.0) {
  Vec<D> v{};
  v[0] = x;
  v[1] = y;
  if constexpr (D == 3) v[2] = z;
  return v;
}

/// A wall outline: the segment a–b in 2D, the quad a–b extruded over z ∈ [0, T] in 3D.
template <int D>
std::vector<Vec<D>> outline(double ax, double ay, double bx, double by, double t) {
  if constexpr (D == 2)
    return {vec<D>(ax, ay), vec<D>(bx, by)};
  else
    return {vec<D>(ax, ay, 0), vec<D>(bx, by, 0), vec<D>(bx, by, t), vec<D>(ax, ay, t)};
}

template <int D>
WallSet<D> make_walls(const Config& cfg, const DemInputs& in) {
  WallSet<D> w;
  const double t = in.thickness;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // extent of the side walls' outline
  if (in.drum) {
    DrumWall d;
    d.present = true;
    d.radius = cfg.real("drum.radius");
    d.omega = cfg.real("drum.angular_velocity");
    d.spin_up = cfg.real("drum.spin_up_time");
    d.z_min = 0.0;
    d.z_max = t;
    w.set_drum(d);
    x0 = y0 = -d.radius;
    x1 = y1 = d.radius;
  } else {
    const double wd = cfg.real("column.width"), h = cfg.real("column.height");
    const double l = cfg.real("column.floor_length");
    const double top = 2.0 * h;
    w.add_plane(plane<D>("floor", vec<D>(0, 0), vec<D>(0, 1), outline<D>(0, 0, l, 0, t)));
    w.add_plane(plane<D>("back_wall", vec<D>(0, 0), vec<D>(1, 0), outline<D>(0, 0, 0, top, t)));
    w.add_plane(plane<D>("end_wall", vec<D>(l, 0), vec<D>(-1, 0), outline<D>(l, 0, l, top, t)));
    w.add_plane(plane<D>("gate", vec<D>(wd, 0), vec<D>(-1, 0), outline<D>(wd, 0, wd, top, t),
                         cfg.real("column.gate_removal_time")));
    x1 = l;
    y1 = top;
  }
  if constexpr (D == 3) {
    if (in.periodic_z) return w;  // no side walls: periodic across the thickness
    auto quad = [&](double z) {
      return std::vector<Vec<D>>{vec<D>(x0, y0, z), vec<D>(x1, y0, z), vec<D>(x1, y1, z),
                                 vec<D>(x0, y1, z)};
    };
    w.add_plane(plane<D>("side_front", vec<D>(0, 0, 0), vec<D>(0, 0, 1), quad(0.0)));
    w.add_plane(plane<D>("side_back", vec<D>(0, 0, t), vec<D>(0, 0, -1), quad(t)));
  }
  return w;
}

/// The system of the run, or of the packing with its own time step `packing_dt` (> 0).
template <int D>
DemSystem<D> make_system(const Config& cfg, const DemInputs& in, double packing_dt = 0.0) {
  const bool packing = packing_dt > 0.0;
  DemSettings<D> s;
  s.time_step = packing ? packing_dt : cfg.real("dem.time_step");
  s.gravity = vec<D>(0.0, -9.81);
  s.skin = in.skin;
  if constexpr (D == 3)
    if (in.periodic_z) s.periodic.set(2, 0.0, in.thickness);
  s.normal = dem::normal_model_named(cfg.string("dem.normal_model"));
  s.list = cfg.string("dem.neighbor_list") == "full" ? dem::ListMode::Full : dem::ListMode::Half;
  s.reorder_interval = static_cast<int>(cfg.integer("dem.reorder_interval"));
  s.parallel_min_particles = static_cast<std::size_t>(cfg.integer("dem.parallel_min_particles"));
  s.rod_length = cfg.real("dem.rod_length");
  s.shaped = in.shaped;
  s.section = in.section;
  s.contact_radius = in.contact_radius;
  if constexpr (D == 3) {
    s.grain = in.grain;
    s.grain_half_length = in.grain_half_length;
  }
  DemSystem<D> sys(s);
  const int mat = sys.add_material(in.material);
  sys.set_pair_settings(mat, mat, packing ? in.pack_pp : in.run_pp);
  sys.set_wall_settings(mat, in.wall_material, packing ? in.pack_wall : in.run_wall);
  sys.set_walls(make_walls<D>(cfg, in));
  return sys;
}

/// The packing time step: dem.packing.time_step, or the guard's limit (packing is preparation:
/// the largest step that is safe, whatever step the run takes).
double packing_time_step(const Config& cfg, const DemInputs& in) {
  const double limit = std::min(0.2 * in.rayleigh_time, in.contact_time / 20.0);
  const double dt = cfg.real("dem.packing.time_step");
  if (dt == 0.0) return limit;
  if (dt > limit && !cfg.boolean("dem.accept_time_step"))
    cfg.fail("dem.packing.time_step",
             fmt::format("exceeds the safe limit {:.4g} s = min(0.2 × Rayleigh time, contact "
                         "time / 20) of the smallest particles; allowed: 0 (that limit) or a "
                         "step <= {:.4g} s, or set dem.accept_time_step = true",
                         limit, limit));
  return dt;
}

/// What the packing does (docs/dem.md "Packing"), resolved from the keys and the procedure.
dem::PackingRequest packing_request(const Config& cfg, const DemInputs& in) {
  dem::PackingRequest req;
  req.drum = in.drum;
  if (in.drum) {
    req.radius = cfg.real("drum.radius");
    req.fill_fraction = cfg.real("drum.fill_fraction");
  } else {
    req.width = cfg.real("column.width");
    req.height = cfg.real("column.height");
  }
  req.thickness = in.thickness;
  req.diameters = in.diameters;
  req.mass_fractions = in.fractions;
  req.seed = static_cast<std::uint64_t>(cfg.integer("case.seed"));
  const bool paper = cfg.string("dem.packing.procedure") == "paper";
  if (paper) {
    // The paper's procedure fixes these two; a value set for them would not be used.
    if (cfg.real("dem.packing.settle_gravity") != 9.81)
      cfg.fail("dem.packing.settle_gravity",
               "is not used with dem.packing.procedure = \"paper\", which settles under "
               "g* = 0.1 m/s^2; allowed: 9.81 (the default), or dem.packing.procedure = \"fast\"");
  }
  constexpr double g = 9.81;
  constexpr double kPaperGravity = 0.1;  // the paper's g* (PHYSICS.md §3)
  req.settle.gravity = paper ? kPaperGravity : cfg.real("dem.packing.settle_gravity");
  req.settle.damping = cfg.real("dem.packing.settle_damping");
  req.settle.max_time = cfg.real("dem.packing.settle_time");
  // Speeds scale as √(g h) under gravity and as g/c under the drag: the rest speed with g*.
  req.settle.rest_speed = cfg.real("dem.packing.rest_speed") * req.settle.gravity / g;
  req.compress.enabled = paper || cfg.boolean("dem.packing.compress");
  if (req.compress.enabled) {
    req.compress.pressure = cfg.real("dem.packing.compress_pressure");
    req.compress.speed = cfg.real("dem.packing.compress_speed");
    req.compress.hold_time = cfg.real("dem.packing.compress_hold_time");
  }
  req.relax.time = cfg.real("dem.packing.relax_time");
  req.relax.until_rest = !paper;
  // fast: the settling drag also damps the relaxation (it exerts no force on a bed at rest, so
  // the bed it leaves at rest is at rest without it); the paper relaxes without drag.
  req.relax.damping = paper ? 0.0 : req.settle.damping;
  req.relax.rest_speed = cfg.real("dem.packing.rest_speed");
  req.overfill = cfg.real("dem.packing.overfill");
  return req;
}

/// Packs the case (docs/dem.md "Packing"), with a progress line on `progress` if given.
template <int D>
dem::PackingReport pack(const Config& cfg, const dem::PackingRequest& request, DemSystem<D>& sys,
                        std::ostream* progress, dem::PackingRanks<D>* ranks = nullptr) {
  dem::PackingRequest req = request;
  std::unique_ptr<ProgressReporter> line;
  if (progress) {
    line = std::make_unique<ProgressReporter>(std::nan(""), cfg.real("output.progress_interval"),
                                              *progress, stderr_is_terminal());
    req.observer = [&](const dem::PackingStatus& s) {
      if (s.begins)
        line->begin_phase(fmt::format("packing {}", s.phase), s.end_time, s.end_is_bound);
      line->set_detail(fmt::format("N {}  v_max {:.3g} m/s  KE {:.3g} J", s.particles, s.max_speed,
                                   s.kinetic_energy));
      line->update(s.time, s.step);
    };
  }
  try {
    dem::PackingReport r = dem::pack<D>(sys, req, ranks);
    if (line) line->finish();
    return r;
  } catch (const std::runtime_error& e) {
    if (line) line->finish();
    throw RunError(std::string("DEM packing: ") + e.what());
  }
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

/// The packing cache's key: every value the packing uses, resolved (scaled diameters, the
/// packing's time step, skin, contact constants, what the procedure does), each printed as the
/// shortest text that reads back as the same number. A key set to its default, or a default
/// spelled out (dem.skin = 0 or its 0.25 d_min), gives the same key; a key that the packing
/// does not read (the run's μ_s, a compression setting with no compression) is not in it.
template <int D>
std::string packing_key(const DemInputs& in, const DemSettings<D>& s, const dem::PackingRequest& r,
                        const std::string& walls) {
  // The version names the algorithm and the state's layout (v3: rms-speed rest, trim until the
  // height, the report stored with the state; v4: orientations in the state; v5: the principal
  // moments in the state, 3D shaped grains; v6: the drum's contact of shaped grains by the
  // farthest point's global search; v7: a column too short for the measuring window measured
  // whole), so a cache written otherwise is not read.
  std::string k = fmt::format("granflow-dem-packing-v7\ndim={}\n", D);
  auto num = [&k](const char* name, double v) { k += fmt::format("{}={}\n", name, v); };
  auto list = [&k](const char* name, const std::vector<double>& v) {
    k += fmt::format("{}=[{}]\n", name, fmt::join(v, ","));
  };
  k += fmt::format("container={}\n", r.drum ? "drum" : "column");
  num("width", r.width);
  num("height", r.height);
  num("radius", r.radius);
  num("fill_fraction", r.fill_fraction);
  num("thickness", r.thickness);
  k += "walls=" + walls + "\n";
  list("diameters", r.diameters);
  list("mass_fractions", r.mass_fractions);
  k += fmt::format("seed={}\n", r.seed);
  for (const auto* m : {&in.material, &in.wall_material}) {
    num("E", m->youngs_modulus);
    num("nu", m->poisson_ratio);
    num("rho", m->density);
  }
  const auto& c = in.pack_pp;
  num("friction", c.friction);
  num("rolling_friction", c.rolling_friction);
  num("rolling_damping", c.rolling_damping);
  num("beta", c.beta);
  if (s.normal == dem::normal_model_named("linear")) num("linear_stiffness", c.linear_stiffness);
  k += fmt::format("clamp={}\nnormal={}\n", c.clamp_normal_force, static_cast<int>(s.normal));
  num("time_step", s.time_step);
  num("skin", s.skin);
  num("rod_length", s.rod_length);
  k += fmt::format("shaped={}\n", s.shaped);
  if (s.shaped) k += fmt::format("contact_radius={}\n", static_cast<int>(s.contact_radius));
  if (s.shaped && D == 2) {
    num("section_a", s.section.a);
    num("section_b", s.section.b);
    num("section_n", s.section.n);
  }
  if constexpr (D == 3) {
    if (s.shaped) {
      num("grain_a", s.grain.a);
      num("grain_b", s.grain.b);
      num("grain_c", s.grain.c);
      num("grain_n1", s.grain.n1);
      num("grain_n2", s.grain.n2);
      num("grain_half_length", s.grain_half_length);
    }
  }
  k += fmt::format("list={}\nreorder={}\nperiodic_z={}\n", static_cast<int>(s.list),
                   s.reorder_interval, in.periodic_z);
  num("settle_gravity", r.settle.gravity);
  num("settle_damping", r.settle.damping);
  num("settle_time", r.settle.max_time);
  num("settle_min_time", r.settle.min_time);
  num("settle_rest_speed", r.settle.rest_speed);
  k += fmt::format("compress={}\n", r.compress.enabled);
  if (r.compress.enabled) {
    num("compress_pressure", r.compress.pressure);
    num("compress_speed", r.compress.speed);
    num("compress_hold_time", r.compress.hold_time);
  }
  num("relax_time", r.relax.time);
  num("relax_damping", r.relax.damping);
  k += fmt::format("relax_until_rest={}\n", r.relax.until_rest);
  num("relax_min_time", r.relax.min_time);
  num("relax_rest_speed", r.relax.rest_speed);
  num("overfill", r.overfill);
  k += fmt::format("max_trims={}\nmaterial={}\n", r.max_trims, r.material);
  return k;
}

void put_report(BinaryWriter& w, const dem::PackingReport& r, double seconds) {
  w.put(static_cast<std::uint64_t>(r.inserted));
  w.put(static_cast<std::uint64_t>(r.particles));
  w.put(r.height);
  w.put(r.packing_fraction);
  w.put(r.mean_contacts);
  w.put(static_cast<std::int64_t>(r.trims));
  w.put(r.simulated_time);
  w.put(static_cast<std::int64_t>(r.steps));
  w.put(seconds);
}

void get_report(BinaryReader& in, dem::PackingReport& r, double& seconds) {
  r.inserted = static_cast<std::size_t>(in.get<std::uint64_t>());
  r.particles = static_cast<std::size_t>(in.get<std::uint64_t>());
  in.get(r.height);
  in.get(r.packing_fraction);
  in.get(r.mean_contacts);
  r.trims = static_cast<int>(in.get<std::int64_t>());
  in.get(r.simulated_time);
  r.steps = in.get<std::int64_t>();
  in.get(seconds);
}

/// Opens the packing cache `file` and reads its key and report; `state` then reads on from the
/// start of the packed state. False where there is no file or it holds another key.
bool read_cache(const std::filesystem::path& file, const std::string& key,
                dem::PackingReport& report, double& seconds,
                const std::function<void(BinaryReader&)>& state) {
  std::ifstream f(file, std::ios::binary);
  if (!f) return false;
  BinaryReader r(f);
  std::string stored;
  r.get(stored);
  if (stored != key) return false;
  get_report(r, report, seconds);
  state(r);
  return true;
}

/// The packing cache `file` (its key and report read) for a set-up by bricks: kept open, so
/// that each of its reads, the positions first and the share later, sees the same file even
/// if another run writes the cache meanwhile.
template <int D>
std::unique_ptr<dem::StateOnDisk<D>> open_state(const std::filesystem::path& file,
                                                const std::string& key, dem::PackingReport& report,
                                                double& seconds, const SharedFileReading* reading) {
  // With `reading`, every rank reads the file in lockstep from rank 0's copy.
  std::shared_ptr<std::istream> f;
  if (reading != nullptr)
    f = reading->open(file, 0);
  else
    f = std::make_shared<std::ifstream>(file, std::ios::binary);
  const RunError unreadable(
      fmt::format("cannot read the packing cache {}, which the set-up has just checked or written",
                  file.string()));
  if (!*f) throw unreadable;
  BinaryReader r(*f);
  std::string stored;
  r.get(stored);
  if (stored != key) throw unreadable;
  get_report(r, report, seconds);
  const std::streampos at = f->tellg();
  auto disk = std::make_unique<dem::StateOnDisk<D>>();
  disk->read = [f, at](const std::function<void(BinaryReader&)>& state) {
    f->clear();
    f->seekg(at);
    BinaryReader in(*f);
    state(in);
  };
  return disk;
}

/// Packs in `packing` and writes the bytes of the cache file, its key, report and state, to
/// `bytes` (one buffer, which the run then reads its state from); the packing's particles are
/// then given back, so that the run's are not held beside them.
template <int D>
void pack_bytes(const Config& cfg, const dem::PackingRequest& request, DemSystem<D>& packing,
                const std::string& key, std::ostream* progress, std::stringstream& bytes) {
  const double t0 = monotonic_seconds();
  const dem::PackingReport report = pack<D>(cfg, request, packing, progress);
  const double seconds = monotonic_seconds() - t0;
  BinaryWriter w(bytes);
  w.put(key);
  put_report(w, report, seconds);
  packing.save_state(w);
  packing.release_share();
}

/// Writes the packing cache `file` (none when empty), whole or not at all.
void write_cache(const std::filesystem::path& file, std::string_view bytes) {
  if (file.empty()) return;
  std::filesystem::create_directories(file.parent_path());
  write_file_atomic(file, bytes);
}

/// Packs by bricks (every rank its brick's grains, PackingShare::bricks) and has rank 0 write
/// the cache `file`, its key, report and the whole bed, streamed (no rank holds the bed whole).
template <int D>
void pack_by_bricks(const Config& cfg, const dem::PackingRequest& request, DemSystem<D>& packing,
                    const std::string& key, std::ostream* progress, dem::PackingRanks<D>& ranks,
                    const std::filesystem::path& file) {
  const double t0 = monotonic_seconds();
  dem::PackingReport report;
  try {
    report = pack<D>(cfg, request, packing, progress, &ranks);
  } catch (const RunError& e) {
    // The packing's verdicts are reduced over the ranks: every rank fails at the same point.
    throw CollectiveRunError(e.what());
  }
  const double seconds = monotonic_seconds() - t0;
  if (file_writes_enabled()) std::filesystem::create_directories(file.parent_path());
  write_file_atomic_streamed(file, [&](std::ostream& f) {
    BinaryWriter w(f);
    w.put(key);
    put_report(w, report, seconds);
    ranks.write_state(w, packing);
  });
  packing.release_share();  // the run reads its share from the file
}

/// The bed at rest (docs/dem.md Grain stiffness): the estimated largest overlap of the
/// smallest grains on the floor; refused (exit 2) above dem.max_overlap, where the run stops.
dem::StaticOverlap static_overlap(const Config& cfg, const DemInputs& in, int dim) {
  dem::StaticOverlapInputs s;
  s.dimension = dim;
  if (in.drum) {
    const double r = cfg.real("drum.radius");
    s.depth = dem::circle_fill_level(r, cfg.real("drum.fill_fraction") * M_PI * r * r) + r;
  } else {
    s.depth = cfg.real("column.height");
  }
  s.solid_density = in.material.density;
  s.packing_fraction = dim == 2 ? kDensePacking2d : kDensePacking3d;
  s.diameter = in.d_min;
  s.rod_length = cfg.real("dem.rod_length");
  s.e_star = dem::effective_youngs_modulus(in.material, in.wall_material);
  const bool linear = cfg.string("dem.normal_model") == "linear";
  if (linear) s.linear_stiffness = in.run_pp.linear_stiffness;
  const dem::StaticOverlap o = dem::estimate_static_overlap(s);
  const double limit = cfg.real("dem.max_overlap");
  if (o.ratio > limit && !cfg.boolean("dem.accept_overlap")) {
    // Hertz: δ ∝ E^{-2/3}, so E must grow by (ratio/limit)^{3/2}; linear: k_n by ratio/limit.
    const double factor = linear ? o.ratio / limit : std::pow(o.ratio / limit, 1.5);
    cfg.fail(linear ? "dem.linear_stiffness" : "material.youngs_modulus",
             fmt::format("gives grains too soft for this case: a bed {:.3g} m deep presses the "
                         "smallest grains ({:.3g} m) into the floor by an estimated {:.0f} % of "
                         "their diameter ({} law at {:.0f} x the mean weight per grain), above "
                         "dem.max_overlap = {}, where the run stops; use a {} of at least {:.3g} "
                         "{}, or set dem.accept_overlap = true",
                         s.depth, s.diameter, 100.0 * o.ratio, linear ? "linear" : "Hertz",
                         dem::kPeakForceRatio, limit, linear ? "stiffness" : "Young's modulus",
                         factor * (linear ? s.linear_stiffness : in.material.youngs_modulus),
                         linear ? "N/m" : "Pa"));
  }
  return o;
}

template <int D>
std::unique_ptr<Simulation> build(const Config& cfg, const std::string& cache_dir,
                                  std::ostream* progress, const PackingShare* share) {
  const DemInputs in = read_inputs(cfg, D);
  const double dt = cfg.real("dem.time_step");
  // Time-step guard (docs/dem.md): Δt <= 0.2 T_R and <= t_c / 20.
  const double limit = std::min(0.2 * in.rayleigh_time, in.contact_time / 20.0);
  if (dt > limit && !cfg.boolean("dem.accept_time_step"))
    cfg.fail("dem.time_step",
             fmt::format("exceeds the safe limit {:.4g} s = min(0.2 × Rayleigh time {:.4g} s, "
                         "contact time {:.4g} s / 20) of the smallest particles; use a smaller "
                         "time step or set dem.accept_time_step = true",
                         limit, in.rayleigh_time, in.contact_time));

  const dem::StaticOverlap rest = static_overlap(cfg, in, D);

  DemSystem<D> run = make_system<D>(cfg, in);
  DemSystem<D> packing = make_system<D>(cfg, in, packing_time_step(cfg, in));
  const dem::PackingRequest request = packing_request(cfg, in);
  const std::string walls =
      in.drum ? "drum" : fmt::format("floor_length={}", cfg.real("column.floor_length"));
  const std::string key = packing_key<D>(in, packing.settings(), request, walls);
  const std::uint64_t hash = fnv1a(key);
  std::filesystem::path file;
  if (!cache_dir.empty())
    file = std::filesystem::path(cache_dir) / fmt::format("dem_packing_{:016x}.bin", hash);
  bool loaded = false;
  dem::PackingReport report;
  double pack_seconds = 0.0;
  std::size_t particles = 0;
  double mass = 0.0;
  std::unique_ptr<dem::StateOnDisk<D>> on_disk;
  int packing_ranks = 1;  // the ranks that packed the bed now (by bricks)
  if (share != nullptr && !file.empty()) {
    // Set-up by bricks (docs/parallel.md): the packer reads the whole cached state through,
    // keeping nothing; where it is missing, damaged or of another key, the ranks pack it by
    // bricks (or the packer alone); then every rank reads the positions and radii, and later
    // only its brick's particles.
    if (share->packer) {
      try {
        loaded = read_cache(file, key, report, pack_seconds,
                            [&](BinaryReader& state) { run.scan_state(state, nullptr, true); });
      } catch (const RunError&) {
        loaded = false;  // damaged cache: pack again
      }
    }
    if (std::unique_ptr<dem::PackingRanks<D>> bricks = share->bricks<D>()) {
      if (!share->from_packer(loaded)) {
        pack_by_bricks<D>(cfg, request, packing, key, progress, *bricks, file);
        packing_ranks = bricks->size();
      }
    } else if (share->packer && !loaded) {
      std::stringstream bytes;
      pack_bytes<D>(cfg, request, packing, key, progress, bytes);
      write_cache(file, bytes.view());
    }
    share->wait_for_packer();
    on_disk = open_state<D>(file, key, report, pack_seconds, share->reading);
    on_disk->read([&](BinaryReader& state) { mass = run.scan_state(state, on_disk.get(), false); });
    particles = static_cast<std::size_t>(on_disk->count);
  } else {
    try {
      if (!file.empty())
        loaded = read_cache(file, key, report, pack_seconds,
                            [&](BinaryReader& state) { run.load_state(state); });
    } catch (const RunError&) {
      loaded = false;  // damaged cache: pack again
    }
    if (!loaded) {
      std::stringstream bytes;
      pack_bytes<D>(cfg, request, packing, key, progress, bytes);
      BinaryReader r(bytes);
      std::string stored;
      r.get(stored);
      get_report(r, report, pack_seconds);
      run.load_state(r);  // the run's own contact parameters and time step, the packed state
      write_cache(file, bytes.view());
    }
    particles = run.particles().size();
    for (double m : run.particles().m) mass += m;
  }

  dem::HealthLimits<D> lim;
  lim.max_overlap_ratio = cfg.real("dem.max_overlap");
  const double pad = 2.0 * in.d_max;
  if (in.drum) {
    const double r = cfg.real("drum.radius") + pad;
    lim.domain_lo = vec<D>(-r, -r, -pad);
    lim.domain_hi = vec<D>(r, r, in.thickness + pad);
  } else {
    lim.domain_lo = vec<D>(-pad, -pad, -pad);
    lim.domain_hi = vec<D>(cfg.real("column.floor_length") + pad, 50.0 * cfg.real("column.height"),
                           in.thickness + pad);
  }

  std::vector<Quantity> q = {
      {"particles", static_cast<double>(particles), "-",
       loaded ? "packing read from the cache" : "packed now"},
      {"total_mass", mass, "kg", D == 2 ? "rods of length dem.rod_length" : ""},
      {"smallest_diameter", in.d_min, "m", "after dem.diameter_scale"},
      {"largest_diameter", in.d_max, "m", "after dem.diameter_scale"},
      {"impact_speed", in.impact_speed, "m/s", "representative: sqrt(2 g H)"},
      {"contact_time", in.contact_time, "s",
       fmt::format("{} contact of two smallest particles; dt / t_c = {:.3g}",
                   cfg.string("dem.normal_model"), dt / in.contact_time)},
      {"rayleigh_time", in.rayleigh_time, "s",
       fmt::format("smallest particle; dt / T_R = {:.3g}", dt / in.rayleigh_time)},
      {"time_step", dt, "s",
       fmt::format("limit {:.4g} s = min(0.2 T_R, t_c/20); dt / limit = {:.3g}", limit,
                   dt / limit)},
      {"static_overlap", rest.ratio, "-",
       fmt::format("estimated largest overlap at rest / smallest diameter ({:.3g} N = {:.0f} x "
                   "the mean weight per bottom grain){}",
                   rest.peak_force, dem::kPeakForceRatio,
                   rest.ratio > kSoftGrainOverlap
                       ? fmt::format("; above {:.0f} %: soft grains, the flow depends on E "
                                     "(docs/dem.md Grain stiffness)",
                                     100.0 * kSoftGrainOverlap)
                       : "")},
      {"damping_beta", in.run_pp.beta, "-",
       fmt::format("from e = {} with the {} mapping", cfg.real("dem.restitution"),
                   cfg.string("dem.normal_model") == "linear" ? "linear"
                                                              : cfg.string("dem.damping_mapping"))},
  };
  const std::string source =
      loaded ? fmt::format("read from the cache; packed in {:.1f} s", pack_seconds)
      : packing_ranks > 1
          ? fmt::format("packed by bricks on {} ranks in {:.1f} s", packing_ranks, pack_seconds)
          : fmt::format("packed in {:.1f} s", pack_seconds);
  const std::string procedure = cfg.string("dem.packing.procedure");
  q.push_back({"packing_particles", static_cast<double>(report.particles), "-",
               fmt::format("{} procedure, {} inserted; {}", procedure, report.inserted, source)});
  q.push_back({"packing_height", report.height, "m",
               in.drum ? std::string("the drum's fill level")
                       : fmt::format("mean height of the bed (solid / (packing fraction x "
                                     "width{})), column.height = {:.4g} m",
                                     D == 3 ? " x thickness" : "", request.height)});
  q.push_back({"packing_trims", static_cast<double>(report.trims), "-",
               "trim + relax rounds until the column's height"});
  q.push_back({"packing_fraction", report.packing_fraction, "-",
               in.drum ? "grains' volume over the segment below the fill level"
                       : "solid fraction of the bed away from the walls and the surface"});
  q.push_back({"packing_contact_number", report.mean_contacts, "-",
               "mean particle-particle contacts per grain (rattlers included)"});
  q.push_back(
      {"packing_time", report.simulated_time, "s",
       fmt::format("simulated, {} steps of {:.4g} s", report.steps, packing.settings().time_step)});
  q.push_back({"packing_steps", static_cast<double>(report.steps), "-",
               fmt::format("of {:.4g} s (dem.packing.time_step)", packing.settings().time_step)});
  q.push_back({"packing_seconds", pack_seconds, "s",
               loaded ? "wall time when it was packed (read from the cache now)"
                      : "wall time of this packing"});
  if (in.shaped && D == 3) {
    const dem::Superquadric g = run.grain_shape(0.5 * in.d_min);
    q.push_back({"grain_blockiness", in.grain.n2, "-",
                 fmt::format("grains are the superquadric (|x/a|^n2 + |y/b|^n2)^(n1/n2) + "
                             "|z/c|^n1 = 1, n1 = {:.3g}, n2 = {:.3g} ({}); smallest a = {:.4g} m, "
                             "b = {:.4g} m, c = {:.4g} m; R* from the volume-equivalent radius",
                             in.grain.n1, in.grain.n2, cfg.string("dem.shape"), g.a, g.b, g.c)});
  }
  if (in.shaped && D == 2)
    q.push_back({"section_blockiness", in.section.n, "-",
                 fmt::format("grains are the superellipse |x/a|^n + |y/b|^n = 1, a = d/2, b/a = "
                             "{:.3g} ({}); R* from the area-equivalent radius",
                             in.section.b, cfg.string("dem.shape"))});
  if (D == 3)
    q.push_back({"slab_thickness", in.thickness, "m",
                 in.periodic_z ? "periodic in z (dem.periodic_z)" : "walled in z"});
  auto sim = std::make_unique<dem::DemSimulation<D>>(std::move(run), lim, std::move(q));
  sim->set_state_on_disk(std::move(on_disk));
  return sim;
}

}  // namespace

std::unique_ptr<Simulation> make_dem_simulation(const Config& cfg,
                                                const std::string& packing_cache_dir,
                                                std::ostream* progress, const PackingShare* share) {
  if (cfg.integer("case.dimension") == 3) return build<3>(cfg, packing_cache_dir, progress, share);
  return build<2>(cfg, packing_cache_dir, progress, share);
}

}  // namespace granflow

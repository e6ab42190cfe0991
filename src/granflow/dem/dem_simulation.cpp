#include "granflow/dem/dem_simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>

namespace granflow::dem {

namespace {

/// How a shaped grain is drawn and measured in a frame.
struct GrainPicture {
  std::array<double, 4> q;           // orientation quaternion (w, x, y, z)
  std::array<double, 3> axes;        // half-axes a, b, c
  std::array<double, 2> blockiness;  // n1 (along the rod), n2 (of the section)
  double extent, half_width;         // support function along +y and +x
  double volume;                     // area (2D, per unit depth) or volume (3D)
};

template <int D>
GrainPicture grain_picture(const DemSystem<D>& sys, std::size_t i) {
  const auto& p = sys.particles();
  GrainPicture g;
  if constexpr (D == 2) {
    // The section: the z = 0 cut of a rod of length L, turned about z.
    const double th = p.q[i];
    const Superellipse s = sys.settings().section.scaled(p.r[i]);
    g.q = {std::cos(0.5 * th), 0.0, 0.0, std::sin(0.5 * th)};
    g.axes = {s.a, s.b, 0.5 * sys.settings().rod_length};
    g.blockiness = {2.0, s.n};
    const Turn2 r(th);
    Vec2 pt;
    g.extent = s.support(r.to_body(Vec2{{0.0, 1.0}}), pt);
    g.half_width = s.support(r.to_body(Vec2{{1.0, 0.0}}), pt);
    g.volume = s.area();
  } else {
    const Superquadric s = sys.grain_shape(p.r[i]);
    g.q = p.q[i];
    g.axes = {s.a, s.b, s.c};
    g.blockiness = {s.n1, s.n2};
    const Quaternion q{p.q[i][0], p.q[i][1], p.q[i][2], p.q[i][3]};
    Vec3 pt;
    g.extent = s.support(q.rotate_inverse(Vec3{{0.0, 1.0, 0.0}}), pt);
    g.half_width = s.support(q.rotate_inverse(Vec3{{1.0, 0.0, 0.0}}), pt);
    g.volume = s.volume();
  }
  return g;
}

}  // namespace

template <int D>
ParticleFrame DemSimulation<D>::particles() const {
  const auto& p = sys_.particles();
  const std::size_t n = sys_.owned();  // without the ghosts of a domain decomposition
  ParticleFrame f;
  f.dimension = D;
  f.time = sys_.time();
  f.positions.resize(n);
  f.extents.assign(p.r.begin(), p.r.begin() + n);
  Field vel{"velocity", 3, std::vector<double>(3 * n)};
  Field ang{"angular_velocity", 3, std::vector<double>(3 * n)};
  Field rad{"radius", 1, std::vector<double>(p.r.begin(), p.r.begin() + n)};
  Field id{"id", 1, std::vector<double>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    f.positions[i] = to3(p.x[i]);
    const auto v = to3(p.v[i]);
    const Vec3 w = rot_to3(p.w[i]);
    for (int k = 0; k < 3; ++k) {
      vel.values[3 * i + k] = v[k];
      ang.values[3 * i + k] = w[k];
    }
    id.values[i] = p.id[i];
  }
  f.fields = {std::move(vel), std::move(ang), std::move(rad), std::move(id)};
  if (sys_.shaped()) {
    // Shaped grains: the orientation quaternion (w, x, y, z), the half-axes and blockiness
    // (ParaView: docs/dem.md Shaped grains), the height and half-width above the centre from
    // the support function, and the area (2D) or volume (3D).
    Field quat{"orientation", 4, std::vector<double>(4 * n)};
    Field axes{"shape_half_axes", 3, std::vector<double>(3 * n)};
    Field block{"shape_blockiness", 2, std::vector<double>(2 * n)};
    f.half_widths.resize(n);
    f.volumes.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const GrainPicture g = grain_picture(sys_, i);
      std::copy(g.q.begin(), g.q.end(), quat.values.begin() + 4 * i);
      std::copy(g.axes.begin(), g.axes.end(), axes.values.begin() + 3 * i);
      std::copy(g.blockiness.begin(), g.blockiness.end(), block.values.begin() + 2 * i);
      f.extents[i] = g.extent;
      f.half_widths[i] = g.half_width;
      f.volumes[i] = g.volume;
    }
    f.fields.push_back(std::move(quat));
    f.fields.push_back(std::move(axes));
    f.fields.push_back(std::move(block));
  }
  return f;
}

template <int D>
std::vector<Quantity> DemSimulation<D>::diagnostics() const {
  const ContactStats c = sys_.contact_stats();
  std::vector<Quantity> d = {
      {"kinetic_energy", sys_.kinetic_energy(), "J",
       D == 2 ? "translational, rods of length L" : ""},
      {"rotational_energy", sys_.rotational_energy(), "J", ""},
      {"max_overlap_ratio", c.max_overlap_ratio, "-", "max overlap / smaller diameter"},
      {"contacts", static_cast<double>(c.contacts), "-", "particle-particle + particle-wall"},
      {"list_builds", static_cast<double>(sys_.list_builds()), "-", "Verlet list rebuilds"},
  };
  if (sys_.shaped()) {
    const ShapeSolveStats s = sys_.shape_solve_stats();
    d.push_back({"shape_contact_solves", static_cast<double>(s.solves), "-",
                 "shaped pairs within their bounding boxes, solved for the midway point"});
    d.push_back({"newton_iterations_per_solve",
                 s.solves > 0 ? static_cast<double>(s.iterations) / s.solves : 0.0, "-", ""});
    d.push_back({"shape_solve_fallbacks", static_cast<double>(s.fallbacks), "-",
                 "Newton did not converge; the support-function search placed the contact"});
    d.push_back({"shape_unresolved_contacts", static_cast<double>(s.unresolved), "-",
                 "neither solve placed the contact (skipped)"});
  }
  return d;
}

template <int D>
std::optional<std::string> DemSimulation<D>::health_problem() const {
  const auto& p = sys_.particles();
  const auto where = [&](std::size_t i, const std::string& what) {
    return fmt::format("DEM step {} (t = {:.6g} s): particle id {}: {}", sys_.step_index(),
                       sys_.time(), p.id[i], what);
  };
  for (std::size_t i = 0; i < sys_.owned(); ++i) {
    for (int k = 0; k < D; ++k) {
      if (!std::isfinite(p.x[i][k])) return where(i, "position is not finite");
      if (!std::isfinite(p.v[i][k])) return where(i, "velocity is not finite");
      if (p.x[i][k] < limits_.domain_lo[k] || p.x[i][k] > limits_.domain_hi[k])
        return where(i, fmt::format("left the domain: x[{}] = {:.6g} m outside [{:.6g}, {:.6g}]", k,
                                    p.x[i][k], limits_.domain_lo[k], limits_.domain_hi[k]));
    }
    if (!std::isfinite(rot_norm(p.w[i]))) return where(i, "angular velocity is not finite");
  }
  const ContactStats c = sys_.contact_stats();
  if (c.max_overlap_ratio > limits_.max_overlap_ratio)
    return fmt::format(
        "DEM step {} (t = {:.6g} s): particle id {}: overlap / diameter = {:.3g} with {} exceeds "
        "{:.3g} (dem.max_overlap; time step too large or particles too soft)",
        sys_.step_index(), sys_.time(), c.worst_id, c.max_overlap_ratio,
        c.worst_partner >= 0 ? fmt::format("particle id {}", c.worst_partner)
                             : fmt::format("wall {}", -c.worst_partner - 2),
        limits_.max_overlap_ratio);
  return std::nullopt;
}

template class DemSimulation<2>;
template class DemSimulation<3>;

}  // namespace granflow::dem

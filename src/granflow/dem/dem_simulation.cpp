#include "granflow/dem/dem_simulation.hpp"

#include <fmt/format.h>

namespace granflow::dem {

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
  if constexpr (D == 2) {
    if (sys_.shaped()) {
      // Shaped grains: orientation as a quaternion about z, the section's half-axes and
      // blockiness (ParaView: docs/dem.md Shaped grains), the height and half-width above the
      // centre from the support function, and the area.
      const Superellipse& unit = sys_.settings().section;
      Field quat{"orientation", 4, std::vector<double>(4 * n)};
      Field axes{"shape_half_axes", 3, std::vector<double>(3 * n)};
      Field block{"shape_blockiness", 2, std::vector<double>(2 * n)};
      f.half_widths.resize(n);
      f.volumes.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double th = p.q[i];
        quat.values[4 * i] = std::cos(0.5 * th);
        quat.values[4 * i + 3] = std::sin(0.5 * th);
        const Superellipse s = unit.scaled(p.r[i]);
        axes.values[3 * i] = s.a;
        axes.values[3 * i + 1] = s.b;
        axes.values[3 * i + 2] = 0.5 * sys_.settings().rod_length;
        block.values[2 * i] = 2.0;
        block.values[2 * i + 1] = s.n;
        const Turn2 r(th);
        Vec2 pt;
        f.extents[i] = s.support(r.to_body(Vec2{{0.0, 1.0}}), pt);
        f.half_widths[i] = s.support(r.to_body(Vec2{{1.0, 0.0}}), pt);
        f.volumes[i] = s.area();
      }
      f.fields.push_back(std::move(quat));
      f.fields.push_back(std::move(axes));
      f.fields.push_back(std::move(block));
    }
  } else {
    if (sys_.shaped()) {
      // Shaped grains: the orientation quaternion (w, x, y, z), the superquadric's half-axes
      // (a, b, c) and blockiness (n1, n2), the height and half-width above the centre from the
      // support function, and the volume.
      Field quat{"orientation", 4, std::vector<double>(4 * n)};
      Field axes{"shape_half_axes", 3, std::vector<double>(3 * n)};
      Field block{"shape_blockiness", 2, std::vector<double>(2 * n)};
      f.half_widths.resize(n);
      f.volumes.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 4; ++k) quat.values[4 * i + k] = p.q[i][k];
        const Superquadric s = sys_.grain_shape(p.r[i]);
        axes.values[3 * i] = s.a;
        axes.values[3 * i + 1] = s.b;
        axes.values[3 * i + 2] = s.c;
        block.values[2 * i] = s.n1;
        block.values[2 * i + 1] = s.n2;
        const Quaternion q{p.q[i][0], p.q[i][1], p.q[i][2], p.q[i][3]};
        Vec3 pt;
        f.extents[i] = s.support(q.rotate_inverse(Vec3{{0.0, 1.0, 0.0}}), pt);
        f.half_widths[i] = s.support(q.rotate_inverse(Vec3{{1.0, 0.0, 0.0}}), pt);
        f.volumes[i] = s.volume();
      }
      f.fields.push_back(std::move(quat));
      f.fields.push_back(std::move(axes));
      f.fields.push_back(std::move(block));
    }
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

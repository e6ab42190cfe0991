#include "granflow/analysis/velocity_grid.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "granflow/core/error.hpp"

namespace granflow {

VelocityGrid::VelocityGrid(double x_min_, double x_max, double y_min_, double y_max, double cell_)
    : x_min(x_min_), y_min(y_min_), cell(cell_) {
  if (!(cell > 0.0)) throw InputError(fmt::format("velocity grid cell = {} must be > 0 m", cell));
  if (!(x_max > x_min) || !(y_max > y_min))
    throw InputError(
        fmt::format("velocity grid box [{}, {}] x [{}, {}] is empty", x_min, x_max, y_min, y_max));
  nx = static_cast<int>(std::ceil((x_max - x_min) / cell - 1e-9));
  ny = static_cast<int>(std::ceil((y_max - y_min) / cell - 1e-9));
  const auto cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  sum_vx.assign(cells, 0.0);
  sum_vy.assign(cells, 0.0);
  sum_speed.assign(cells, 0.0);
  count.assign(cells, 0);
}

void VelocityGrid::add(const ParticleFrame& frame, const RankReduction& ranks) {
  // The frame's particles on an empty grid of this layout, the processes' grids added, then
  // added to this one.
  VelocityGrid part;
  part.x_min = x_min;
  part.y_min = y_min;
  part.cell = cell;
  part.nx = nx;
  part.ny = ny;
  part.sum_vx.assign(count.size(), 0.0);
  part.sum_vy.assign(count.size(), 0.0);
  part.sum_speed.assign(count.size(), 0.0);
  part.count.assign(count.size(), 0);
  const Field* v = frame.find("velocity");
  const auto stride =
      v != nullptr && v->components >= 2 ? static_cast<std::size_t>(v->components) : 0;
  for (std::size_t p = 0; stride > 0 && p < frame.size() && (p + 1) * stride <= v->values.size();
       ++p) {
    const double fx = (frame.positions[p][0] - x_min) / cell;
    const double fy = (frame.positions[p][1] - y_min) / cell;
    if (!(fx >= 0.0) || !(fy >= 0.0) || fx >= nx || fy >= ny) continue;
    const auto i =
        static_cast<std::size_t>(fx) + static_cast<std::size_t>(nx) * static_cast<std::size_t>(fy);
    const double vx = v->values[p * stride], vy = v->values[p * stride + 1];
    part.sum_vx[i] += vx;
    part.sum_vy[i] += vy;
    part.sum_speed[i] += std::hypot(vx, vy);
    ++part.count[i];
  }
  for (auto* a : {&part.sum_vx, &part.sum_vy, &part.sum_speed}) ranks.sum(*a);
  ranks.sum(part.count);
  add(part);
}

void VelocityGrid::add(const VelocityGrid& o) {
  if (o.nx != nx || o.ny != ny) throw RunError("velocity grids of different layouts added");
  for (std::size_t i = 0; i < count.size(); ++i) {
    sum_vx[i] += o.sum_vx[i];
    sum_vy[i] += o.sum_vy[i];
    sum_speed[i] += o.sum_speed[i];
    count[i] += o.count[i];
  }
}

std::string velocity_grid_csv(const VelocityGrid& g) {
  std::string out =
      "# particle-weighted mean in-plane velocity per grid cell (cell centre x,y; cells with "
      "particles only)\nx_m,y_m,count,vx_m_s,vy_m_s,speed_m_s\n";
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const auto i = static_cast<std::size_t>(ix) +
                     static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(iy);
      if (g.count[i] == 0) continue;
      const double n = static_cast<double>(g.count[i]);
      out += fmt::format("{:.6g},{:.6g},{},{:.6g},{:.6g},{:.6g}\n", g.x_min + (ix + 0.5) * g.cell,
                         g.y_min + (iy + 0.5) * g.cell, g.count[i], g.sum_vx[i] / n,
                         g.sum_vy[i] / n, g.sum_speed[i] / n);
    }
  }
  return out;
}

void VelocityGrid::save_state(BinaryWriter& out) const {
  out.put(x_min);
  out.put(y_min);
  out.put(cell);
  out.put(nx);
  out.put(ny);
  out.put(sum_vx);
  out.put(sum_vy);
  out.put(sum_speed);
  out.put(count);
}

void VelocityGrid::load_state(BinaryReader& in) {
  in.get(x_min);
  in.get(y_min);
  in.get(cell);
  in.get(nx);
  in.get(ny);
  in.get(sum_vx);
  in.get(sum_vy);
  in.get(sum_speed);
  in.get(count);
  const auto cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  if (nx < 0 || ny < 0 || sum_vx.size() != cells || sum_vy.size() != cells ||
      sum_speed.size() != cells || count.size() != cells)
    throw RunError("checkpoint is damaged: velocity grid");
}

}  // namespace granflow

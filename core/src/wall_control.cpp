#include "wall_control.h"

#include <cmath>

namespace shearcell {

void WallControl::kick(World& w, double half) const {
  if (!w.walls()) return;
  w.cell.top_vy += half * (w.cell.wall_fy - confining_ * w.cell.lx) / w.cell.top_mass;
}

void WallControl::move(World& w, double dt) const {
  if (!w.walls()) return;
  DiscState& d = w.d;
  CellState& cell = w.cell;
  cell.top_y += cell.top_vy * dt;
  cell.top_x += cell.top_vx * dt;
  // Wall discs advance incrementally (not from a reference position), so a state restored
  // from a snapshot moves exactly as the original did.
  for (std::size_t i = w.top_begin; i < d.size(); ++i) {
    double x = d.x[i] + cell.top_vx * dt;
    if (x >= cell.lx || x < 0) x -= cell.lx * std::floor(x / cell.lx);
    w.displace(i, cell.top_vx * dt, cell.top_vy * dt);
    d.x[i] = x;
    d.y[i] = cell.top_y;
    d.vx[i] = cell.top_vx;
    d.vy[i] = cell.top_vy;
  }
}

void WallControl::set_shear_speed(World& w, double top_vx) const {
  w.cell.top_vx = top_vx;
  for (std::size_t i = w.top_begin; i < w.d.size(); ++i) w.d.vx[i] = top_vx;
}

void WallControl::glue_vertical_velocity(World& w) const {
  for (std::size_t i = w.top_begin; i < w.d.size(); ++i) w.d.vy[i] = w.cell.top_vy;
}

void WallControl::update_forces(World& w) const {
  if (!w.walls()) return;
  const DiscState& d = w.d;
  double fx = 0, fy = 0, bx = 0, by = 0;
  for (std::size_t i = w.bottom_begin(); i < w.top_begin; ++i) {
    bx += d.fx[i];
    by += d.fy[i];
  }
  for (std::size_t i = w.top_begin; i < d.size(); ++i) {
    fx += d.fx[i];
    fy += d.fy[i];
  }
  w.cell.wall_fx = fx;
  w.cell.wall_fy = fy;
  w.cell.bottom_fx = bx;
  w.cell.bottom_fy = by;
}

}  // namespace shearcell

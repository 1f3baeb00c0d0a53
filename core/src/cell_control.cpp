#include "cell_control.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "measurement.h"
#include "protocol_constants.h"

namespace shearcell {

double CellControl::barostat_mass(const World& w) const {
  if (scene_.boundary.barostat.mass) return *scene_.boundary.barostat.mass;
  // One row of discs: the cell then responds on the time scale of the grains.
  return scene_.particles.density * std::numbers::pi * 0.25 * w.mean_diameter * w.mean_diameter *
         w.cell.lx / w.mean_diameter;
}

double CellControl::barostat_damping(const World& w) const {
  if (scene_.boundary.barostat.damping) return *scene_.boundary.barostat.damping;
  return barostat_mass(w) / (20 * (times_.t_c > 0 ? times_.t_c : times_.dt * 50));
}

void CellControl::compress_at_rate(World& w, const Stage& st) {
  DiscState& d = w.d;
  CellState& cell = w.cell;
  const double dt = times_.dt;
  double rate = kCompressionRatePerContactTime / times_.contact_time();
  if (compresses_to_pressure(scene_, st) && confining() > 0) {
    // Slow down as the load builds up, so the packing is not driven past its target.
    const double load = w.walls() ? cell.stress_yy : 0.5 * (cell.stress_xx + cell.stress_yy);
    rate *= std::clamp(1 - load / confining(), 0.05, 1.0);
  }
  const double factor = std::exp(-rate * dt);
  if (w.walls()) {
    // Lower the top wall and move the grains with it affinely (like a deforming cell),
    // so that closing the gap gives no grain an impact speed.
    const double gap = cell.top_y - cell.bottom_y;
    for (std::size_t i = 0; i < w.free_count; ++i)
      d.y[i] = cell.bottom_y + (d.y[i] - cell.bottom_y) * factor;
    cell.top_vy = -(1 - factor) * gap / dt;  // WallControl::move applies it to the wall
    w.box_motion += (1 - factor) * gap;
    return;
  }
  double target_area = 0;
  if (st.solid_fraction)
    target_area = w.free_area / *st.solid_fraction;
  else if (scene_.boundary.solid_fraction)
    target_area = w.free_area / *scene_.boundary.solid_fraction;
  const double area = cell.lx * cell.ly;
  double f = factor;
  if (target_area > 0) f = std::max(f, std::sqrt(target_area / area));
  if (f >= 1) return;
  for (std::size_t i = 0; i < d.size(); ++i) {
    d.x[i] *= f;
    d.y[i] *= f;
  }
  cell.lx *= f;
  cell.ly *= f;
  cell.le_offset *= f;
  w.affine_contraction /= f;  // discs, images and offset scaled alike (World::refresh_list)
}

void CellControl::advance_lees_edwards(World& w) const {
  CellState& cell = w.cell;
  if (!w.lees_edwards() || cell.shear_rate == 0) return;
  const double shift = cell.shear_rate * cell.ly * times_.dt;
  cell.le_offset += shift;
  cell.le_offset -= cell.lx * std::floor(cell.le_offset / cell.lx);
  w.sheared_strain += std::abs(cell.shear_rate) * times_.dt;  // see World::streaming_rate
}

void CellControl::barostat_kick(World& w, double half) const {
  CellState& cell = w.cell;
  const double m = barostat_mass(w), g = barostat_damping(w);
  if (barostat_x_)
    cell.lx_velocity +=
        half * (cell.ly * (cell.stress_xx - confining()) - g * cell.lx_velocity) / m;
  if (barostat_y_)
    cell.ly_velocity +=
        half * (cell.lx * (cell.stress_yy - confining()) - g * cell.ly_velocity) / m;
}

void CellControl::barostat_drift(World& w, const double (&virial)[2][2]) {
  DiscState& d = w.d;
  CellState& cell = w.cell;
  const double dt = times_.dt;
  const double new_lx = cell.lx + cell.lx_velocity * dt * barostat_x_;
  const double new_ly = cell.ly + cell.ly_velocity * dt * barostat_y_;
  const double sx = new_lx / cell.lx, sy = new_ly / cell.ly;
  // Scaling every distance by s changes the contact energy by -sum f . (s - 1) d.
  box_work_ -= virial[0][0] * (sx - 1) + virial[1][1] * (sy - 1);
  for (std::size_t i = 0; i < d.size(); ++i) {
    d.x[i] *= sx;
    d.y[i] *= sy;
  }
  // Affine in each direction: the stronger contraction brings pairs closer, and an
  // expansion magnifies the displacements recorded before it; either is bounded by the
  // larger of s and 1/s.
  w.affine_contraction *= std::max({sx, sy, 1 / sx, 1 / sy});
  cell.le_offset *= sx;
  cell.lx = new_lx;
  cell.ly = new_ly;
}

void CellControl::update_stress(World& w, const double (&virial)[2][2],
                                const std::array<double, 2>& kinetic) const {
  const double v = cell_volume(w.cell, w.boundary);
  w.cell.stress_xx = (virial[0][0] + kinetic[0]) / v;
  w.cell.stress_yy = (virial[1][1] + kinetic[1]) / v;
}

}  // namespace shearcell

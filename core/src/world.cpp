#include "world.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "measurement.h"
#include "message_number.h"

namespace shearcell {

CellGeometry World::geometry() const {
  CellGeometry g;
  g.lx = cell.lx;
  g.ly = cell.ly;
  g.periodic_y = periodic_y();
  g.offset = lees_edwards() ? cell.le_offset : 0.0;
  g.shear_velocity = lees_edwards() ? cell.shear_rate * cell.ly : 0.0;
  return g;
}

std::optional<Failure> World::finish(BoundaryType type, double skin_setting) {
  boundary = type;
  const std::size_t n = d.size();
  free_count = 0;
  while (free_count < n && d.kind[free_count] == DiscKind::free) ++free_count;
  top_begin = free_count;
  while (top_begin < n && d.kind[top_begin] == DiscKind::bottom_wall) ++top_begin;
  for (std::size_t i = top_begin; i < n; ++i)
    if (d.kind[i] != DiscKind::top_wall)
      return Failure{"invalid_scene",
                     "disc " + std::to_string(i) +
                         " is out of order: the engine stores the free discs first, then the "
                         "bottom wall, then the top wall",
                     std::nullopt, static_cast<std::int64_t>(i),
                     "use a packing written by shearcell (it keeps this order)"};
  free_area = 0;
  double diam = 0;
  for (std::size_t i = 0; i < free_count; ++i) {
    free_area += std::numbers::pi * d.radius[i] * d.radius[i];
    diam += 2 * d.radius[i];
  }
  mean_diameter = free_count ? diam / double(free_count) : 1.0;
  skin = skin_setting > 0 ? skin_setting : 0.3 * 0.5 * mean_diameter;
  disp_x.assign(n, 0);
  disp_y.assign(n, 0);

  double r_max = 0;
  for (double r : d.radius) r_max = std::max(r_max, r);
  max_radius = r_max;
  const double need = 2 * (2 * r_max + skin);
  if (cell.lx < need || (periodic_y() && cell.ly < need))
    return Failure{"invalid_scene",
                   "the cell (" + message_number(cell.lx) + " x " +
                       message_number(periodic_y() ? cell.ly : 0) +
                       ") is too small for discs of radius " + message_number(r_max) +
                       ": each periodic length must be at least " + message_number(need),
                   std::nullopt, std::nullopt, "enlarge boundary.box or use more discs"};
  return std::nullopt;
}

void World::refresh_list(WorkerTeam* team) {
  // A pair whose skin can close has |y separation| < 2 R_max + 4 u all along (u: the largest
  // displacement about the profile), so the profile moved it by at most strain times that.
  // An affine scaling by F < 1 of the discs and their images closes a pair that can come
  // to touch, separated by at most (2 R_max + 2 u) / F, by (1/F - 1) times that: the
  // same bound with the contraction for the strain. Counted as the cell's change of
  // length, a compression of 16384 discs rebuilt the list every ~20 steps.
  const double u = std::sqrt(max_disp2);
  const double profile_motion =
      (sheared_strain + (affine_contraction - 1)) * (2 * max_radius + 4 * u);
  if (!list.stale(u, box_motion + profile_motion)) return;
  list.build(d, geometry(), skin, true, team);
  std::fill(disp_x.begin(), disp_x.end(), 0.0);
  std::fill(disp_y.begin(), disp_y.end(), 0.0);
  max_disp2 = 0;
  box_motion = 0;
  sheared_strain = 0;
  affine_contraction = 1;
}

double World::solid_fraction() const {
  return free_area / cell_volume(cell, boundary);
}

double World::rotational_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < free_count; ++i) e += rotational_energy_of(i);
  return e;
}

double World::kinetic_energy_per_disc() const {
  double e = 0;
  for (std::size_t i = 0; i < free_count; ++i) {
    const double ux = d.vx[i] - streaming_vx(d.y[i]);
    e += 0.5 * d.mass[i] * (ux * ux + d.vy[i] * d.vy[i]) +
         0.5 * d.inertia[i] * d.omega[i] * d.omega[i];
  }
  return free_count ? e / double(free_count) : 0.0;
}

double World::held_pressure() const {
  return walls() ? cell.wall_fy / cell.lx : 0.5 * (cell.stress_xx + cell.stress_yy);
}

}  // namespace shearcell

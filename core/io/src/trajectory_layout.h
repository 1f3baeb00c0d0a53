// The names of trajectory.md in one place: the writer, the readers and `shearcell info`
// all take paths and column lists from here, so the layout cannot drift between them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "shearcell/snapshot.h"

namespace shearcell::io {

struct TrajectoryLayout {
  static constexpr const char* particles = "/particles/discs";
  static constexpr const char* observables = "/observables";
  static constexpr const char* contacts = "/contacts";
  static constexpr const char* parameters = "/parameters";
  static constexpr const char* creator_name = "shearcell";
  /// Per-frame elements under /particles/discs, in the order they are written. `blocked`
  /// (uint8, 1 where mu_c blocked the disc in the last force pass) goes with
  /// angular_velocity: it tells a blocked disc from one that happens to have omega = 0.
  static constexpr std::array<const char*, 7> frame_elements = {
      "position", "velocity", "angle", "angular_velocity", "force", "torque", "blocked"};
  /// Columns of the per-frame /particles/discs/cell element (CellState, field by field):
  /// H5MD's box holds only edges and offset, a packing read from a frame needs the walls too.
  static std::vector<std::string> cell_columns() {
    return {"lx",        "ly",         "lx_velocity", "ly_velocity", "stress_xx", "stress_yy",
            "le_offset", "shear_rate", "bottom_y",    "top_y",       "top_vy",    "top_x",
            "top_vx",    "top_mass",   "wall_fx",     "wall_fy",     "bottom_fx", "bottom_fy"};
  }
  static std::vector<double> cell_row(const CellState& c) {
    return {c.lx,        c.ly,         c.lx_velocity, c.ly_velocity, c.stress_xx, c.stress_yy,
            c.le_offset, c.shear_rate, c.bottom_y,    c.top_y,       c.top_vy,    c.top_x,
            c.top_vx,    c.top_mass,   c.wall_fx,     c.wall_fy,     c.bottom_fx, c.bottom_fy};
  }
  static CellState cell_from_row(const std::vector<double>& r) {
    CellState c;
    double* fields[] = {&c.lx,        &c.ly,        &c.lx_velocity, &c.ly_velocity, &c.stress_xx,
                        &c.stress_yy, &c.le_offset, &c.shear_rate,  &c.bottom_y,    &c.top_y,
                        &c.top_vy,    &c.top_x,     &c.top_vx,      &c.top_mass,    &c.wall_fx,
                        &c.wall_fy,   &c.bottom_fx, &c.bottom_fy};
    for (std::size_t k = 0; k < std::size(fields) && k < r.size(); ++k) *fields[k] = r[k];
    return c;
  }
};

}  // namespace shearcell::io

// The walls (physics.md "Boundaries", walls): the bottom wall is fixed, the top wall
// carries the confining load M_w y'' = F_y - sigma_conf L_x and moves at the shear speed
// V = gamma_dot L_z. Its discs are glued to it; the forces on both walls are summed here.
#pragma once

#include "world.h"

namespace shearcell {

class WallControl {
 public:
  explicit WallControl(double confining_pressure) : confining_(confining_pressure) {}

  /// Half kick of the top wall from the load (not while a compression lowers it).
  void kick(World& w, double half) const;
  /// Moves the top wall and its discs by dt.
  void move(World& w, double dt) const;
  /// Sets the top wall's shear speed V, on the cell and on its discs.
  void set_shear_speed(World& w, double top_vx) const;
  /// The top wall's vertical velocity, set on its discs after a kick.
  void glue_vertical_velocity(World& w) const;
  /// The grains' forces on the top and bottom walls, from the last pass.
  void update_forces(World& w) const;

 private:
  double confining_ = 0;
};

}  // namespace shearcell

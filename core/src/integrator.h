// Velocity Verlet of the free discs (physics.md "Integration"): the half kick and drift
// before the force pass, the second half kick after it, the periodic wrap, and the
// background drag of a compression. Wall discs are moved by wall_control.
#pragma once

#include "world.h"

namespace shearcell {

struct SpinSettings {
  bool torque_active = false;  ///< a torque law is computed: kick omega
  bool spin_any = false;       ///< some disc may spin: advance theta
};

/// v += f/m dt/2, x += v dt (and omega, theta), recording the moves for the neighbour list.
void kick_and_drift(World& w, double dt, SpinSettings spin);

/// v += f/m dt/2 (and omega); returns sum (v_x + v_y), a cheap finiteness check.
double second_kick(World& w, double dt, SpinSettings spin);

/// Brings the free discs back into the cell; through a Lees-Edwards boundary the disc
/// takes the image's offset and velocity.
void wrap_free_discs(World& w);

/// v, omega *= factor for the free discs.
void drag_free_discs(World& w, double factor);

}  // namespace shearcell

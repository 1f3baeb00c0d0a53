// Velocity Verlet of the free discs (physics.md "Integration"): the half kick and drift
// before the force pass, the second half kick after it, the periodic wrap, and the
// background drag of a compression. Wall discs are moved by wall_control.
#pragma once

#include <algorithm>

#include "world.h"

namespace shearcell {

struct SpinSettings {
  bool torque_active = false;  ///< a torque law is computed: kick omega
  bool spin_any = false;       ///< some disc may spin: advance theta
};

/// The discs [begin, end) one thread advances: a share of the team's, or all of them.
struct DiscRange {
  std::size_t begin = 0, end = 0;
};

/// v += f/m dt/2, x += v dt (and omega, theta) for the discs of `range`, recording the
/// moves for the neighbour list; returns the largest squared displacement since the last
/// build among them (the caller keeps it in World::max_disp2).
double kick_and_drift(World& w, double dt, SpinSettings spin, DiscRange range);
/// The same for all discs, on one thread.
inline void kick_and_drift(World& w, double dt, SpinSettings spin) {
  w.max_disp2 = std::max(w.max_disp2, kick_and_drift(w, dt, spin, {0, w.size()}));
}

/// v += f/m dt/2 (and omega) for the discs of `range`; returns sum (v_x + v_y), a cheap
/// finiteness check.
double second_kick(World& w, double dt, SpinSettings spin, DiscRange range);

/// Brings the free discs of `range` back into the cell; through a Lees-Edwards boundary the
/// disc takes the image's offset and velocity.
void wrap_free_discs(World& w, DiscRange range);
inline void wrap_free_discs(World& w) {
  wrap_free_discs(w, {0, w.size()});
}

/// v, omega *= factor for the free discs of `range`.
void drag_free_discs(World& w, double factor, DiscRange range);

}  // namespace shearcell

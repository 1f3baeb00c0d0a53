// The world one step acts on: the discs, the cell, the neighbour list and the bookkeeping
// that decides when the list is rebuilt. Free discs are stored first, [0, free_count),
// then the bottom wall [free_count, top_begin), then the top wall [top_begin, size): the
// hot loops run over a range and never check a disc's kind. The packing generator builds
// discs in this order and every snapshot keeps it; finish() checks it.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "cell_geometry.h"
#include "measurement.h"
#include "neighbor_list.h"
#include "shearcell/disc_state.h"
#include "shearcell/scene.h"
#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"

namespace shearcell {

class WorkerTeam;

struct World {
  DiscState d;
  CellState cell;
  NeighborList list;
  BoundaryType boundary = BoundaryType::periodic;

  // derived from the discs (finish())
  std::size_t free_count = 0;  ///< discs [0, free_count) are free
  std::size_t top_begin = 0;   ///< discs [top_begin, size) are the top wall
  double mean_diameter = 1, free_area = 0, skin = 0;

  // neighbour-list bookkeeping since the last build: the discs' displacements (about the
  // streaming profile under Lees-Edwards, see streaming_rate()), how far images moved, the
  // Lees-Edwards strain, and how far the periodic cell's affine scalings (compression,
  // barostat) shrank a distance or magnified a recorded displacement: the product over the
  // steps of max(f, 1/f) for their factors f
  std::vector<double> disp_x, disp_y;
  double max_disp2 = 0, box_motion = 0, sheared_strain = 0, affine_contraction = 1;
  double max_radius = 0;

  bool walls() const { return boundary == BoundaryType::walls; }
  bool lees_edwards() const { return boundary == BoundaryType::lees_edwards; }
  bool periodic_y() const { return !walls(); }
  std::size_t size() const { return d.size(); }
  std::size_t bottom_begin() const { return free_count; }

  CellGeometry geometry() const;

  /// Derives the counts, the wall ranges and the skin (integration.skin, else 0.3 <R>);
  /// fails when the discs are not stored free first, or the cell is too small for them.
  std::optional<Failure> finish(BoundaryType type, double skin_setting);

  /// Records a disc's move for the list's staleness test.
  void displace(std::size_t i, double ddx, double ddy) {
    const double d2 = record_move(i, ddx, ddy);
    if (d2 > max_disp2) max_disp2 = d2;
  }
  /// The same, leaving max_disp2 to the caller (a thread keeps the largest of its discs'):
  /// returns the disc's squared displacement since the last build.
  double record_move(std::size_t i, double ddx, double ddy) {
    disp_x[i] += ddx;
    disp_y[i] += ddy;
    return disp_x[i] * disp_x[i] + disp_y[i] * disp_y[i];
  }
  /// The shear rate of the profile the list's displacements are taken about: under
  /// Lees-Edwards the images move with the profile, so only motion about it (and the
  /// profile's change of a pair's separation, sheared_strain times its y separation) can
  /// close a pair's skin. The absolute motion grows with the cell height: at a million
  /// discs it rebuilt the list every ~20 steps.
  double streaming_rate() const { return lees_edwards() ? cell.shear_rate : 0.0; }
  /// Rebuilds the list once a disc or the box moved by more than the skin allows.
  void refresh_list(WorkerTeam* team = nullptr);

  // readings of the state
  double solid_fraction() const;
  /// the profile's x velocity at height y
  double streaming_vx(double y) const { return streaming_velocity(cell, boundary, y); }
  double rotational_energy() const;  ///< of the free discs
  double rotational_energy_of(std::size_t i) const {
    return 0.5 * d.inertia[i] * d.omega[i] * d.omega[i];
  }
  /// Kinetic energy per free disc, about the streaming profile, spin included.
  double kinetic_energy_per_disc() const;
  /// The pressure the boundary holds: the top wall's load / L_x, or (s_xx + s_yy) / 2.
  double held_pressure() const;
};

/// The run's time step and normal contact time (fixed for the run).
struct StepTimes {
  double dt = 0, t_c = 0;
  /// The estimated contact time, or 50 steps where the scene gives no way to estimate it.
  double contact_time() const { return t_c > 0 ? t_c : 50 * dt; }
};

}  // namespace shearcell

// Observables of one output step (physics.md "Observables"), from a recording force pass.
#pragma once

#include "force_pass.h"
#include "shearcell/disc_state.h"
#include "shearcell/observables.h"
#include "shearcell/scene.h"
#include "shearcell/snapshot.h"

namespace shearcell {

struct MeasureContext {
  BoundaryType boundary = BoundaryType::periodic;
  double confining_pressure = 0;  ///< 0 when the scene gives none
  double density = 1;
  double mean_diameter = 1;
  bool has_tangential = false;
};

/// Area the stress is averaged over: L_x L_z between the wall centre lines for walls,
/// the cell otherwise.
double cell_volume(const CellState& cell, BoundaryType boundary);

/// x velocity of the mean streaming profile at height y (subtracted for kinetic terms).
/// Inline: the per-step energy and stress sums call it for every disc.
inline double streaming_velocity(const CellState& cell, BoundaryType boundary, double y) {
  if (boundary == BoundaryType::walls) {
    const double gap = cell.top_y - cell.bottom_y;
    return gap > 0 ? cell.top_vx * (y - cell.bottom_y) / gap : 0.0;
  }
  return cell.shear_rate * (y - 0.5 * cell.ly);
}

ObservableRecord measure_observables(const DiscState& discs, const CellState& cell,
                                     const PassTally& tally, const MeasureContext& context);

/// Distance from a wall's centre line to the edge of the band solid_fraction_bulk is
/// measured in: the wall discs' radius plus two mean grain diameters.
double bulk_band_margin(double wall_disc_radius, double mean_diameter);

/// Coordination after repeatedly removing free discs with fewer than two contacts.
double coordination_without_rattlers(const DiscState& discs,
                                     const std::vector<ContactEnds>& contacts);

}  // namespace shearcell

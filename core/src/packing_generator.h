// The initial state of a generated or listed scene: radii, a dilute random placement,
// the rough walls, and the cell.
#pragma once

#include <optional>
#include <vector>

#include "random_stream.h"
#include "shearcell/disc_state.h"
#include "shearcell/scene.h"
#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"

namespace shearcell {

struct GeneratedPacking {
  DiscState discs;
  CellState cell;
  std::optional<Failure> failure;
};

/// Radii per physics.md "Bodies" (uniform_mass: R = Rmin Rmax / (Rmax - z (Rmax - Rmin))).
double draw_radius(const RadiusSpec& spec, RandomStream& random);

GeneratedPacking generate_packing(const Scene& scene, RandomStream& random);

/// Solid fraction the dense state of a generated walls sample is sized for.
inline constexpr double kWallsDesignSolidFraction = 0.84;

}  // namespace shearcell

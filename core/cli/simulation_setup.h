// Builds the Simulation a scene asks for: generated or listed discs, or a prepared packing
// (particles.from_file: a checkpoint with its springs, or a trajectory frame with fresh
// springs), or the resume of a checkpoint of this very scene.
#pragma once

#include <memory>
#include <optional>

#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"

namespace shearcell::cli {

/// Throws io::IoError when a packing cannot be read.
std::unique_ptr<Simulation> make_simulation(const Scene& scene, const EngineOptions& options,
                                            const std::optional<Snapshot>& resume);

}  // namespace shearcell::cli

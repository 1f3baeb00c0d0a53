// Builds the Simulation a scene asks for, the one way the CLI and the service both use:
// the scene's own discs (generated or listed), a prepared packing (particles.from_file: a
// checkpoint with its springs, or with particles.frame a trajectory frame with fresh
// springs), or the resume of a checkpoint of this very run.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"

namespace shearcell::run {

/// Where a run's discs come from.
struct PackingSource {
  enum class Kind {
    scene,             ///< generated or listed discs of the scene
    checkpoint,        ///< a run's final state, springs included
    trajectory_frame,  ///< a stored frame: discs only, springs fresh
    resume,            ///< a checkpoint of this very run: continue it
  };
  Kind kind = Kind::scene;
  std::string path;                  ///< checkpoint, trajectory_frame
  std::int64_t frame = -1;           ///< trajectory_frame: the index (< 0 counts from the end)
  const Snapshot* resume = nullptr;  ///< resume: read by the caller, who checks its scene

  /// The source the scene names: particles.from_file (with frame: a trajectory frame),
  /// else its own discs. A scene with particles.external_packing names none: its caller
  /// (the service, for from_job) builds the source with packing_file.
  static PackingSource of(const Scene& scene);
  /// A prepared packing's file: a checkpoint, or with a frame that trajectory frame.
  static PackingSource packing_file(const std::string& path, std::optional<std::int64_t> frame);
  static PackingSource resuming(const Snapshot& checkpoint);
};

/// Throws io::IoError when a packing cannot be read, std::invalid_argument when the scene's
/// discs come from an external packing and the source is the scene. A checkpoint source naming a
/// trajectory takes the checkpoint beside it (<trajectory>.ckpt, the CLI's default name)
/// when there is one: users often name the trajectory of the run they mean.
std::unique_ptr<Simulation> make_simulation(const Scene& scene, const PackingSource& source,
                                            const EngineOptions& options);

}  // namespace shearcell::run

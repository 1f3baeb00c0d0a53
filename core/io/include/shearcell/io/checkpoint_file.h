// Checkpoints: a Snapshot in its own HDF5 file, replaced atomically (temporary file,
// fsync, rename) so that a crash leaves the previous checkpoint intact.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "shearcell/snapshot.h"

namespace shearcell::io {

void write_checkpoint(const std::string& path, const Snapshot& snapshot,
                      const std::string& scene_json);
/// Throws IoError (missing file, not a checkpoint, corrupt) with a message saying which.
Snapshot read_checkpoint(const std::string& path, std::string* scene_json = nullptr);

/// A trajectory frame as a packing (discs only; springs fresh). frame < 0: the last frame.
Snapshot read_trajectory_frame(const std::string& trajectory_path, std::int64_t frame);

/// What a trajectory or checkpoint file holds, as text for `shearcell info`.
std::string describe_file(const std::string& path);

}  // namespace shearcell::io

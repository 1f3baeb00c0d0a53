// Checkpoints: a Snapshot in its own HDF5 file, replaced atomically (temporary file,
// fsync, rename) so that a crash leaves the previous checkpoint intact.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/observables.h"
#include "shearcell/snapshot.h"

namespace shearcell::io {

/// Writes to checkpoint_temp_path(path), fsyncs, renames over `path`: a failure at any
/// point leaves the previous checkpoint intact. Throws IoError.
void write_checkpoint(const std::string& path, const Snapshot& snapshot,
                      const std::string& scene_json);
/// The temporary a checkpoint is written to before it replaces `path`.
std::string checkpoint_temp_path(const std::string& path);
/// Throws IoError (missing file, not a checkpoint, corrupt) with a message saying which.
Snapshot read_checkpoint(const std::string& path, std::string* scene_json = nullptr);

/// A trajectory frame as a packing (discs only; springs fresh). frame < 0: the last frame.
Snapshot read_trajectory_frame(const std::string& trajectory_path, std::int64_t frame);

/// The observable records of a trajectory, in order (stage names are not stored: callers
/// take them from the scene's protocol by stage_index). limit < 0: all of them.
std::vector<ObservableRecord> read_trajectory_observables(const std::string& trajectory_path,
                                                          std::int64_t limit = -1);

/// What a trajectory or checkpoint file holds, as text for `shearcell info`.
std::string describe_file(const std::string& path);

}  // namespace shearcell::io

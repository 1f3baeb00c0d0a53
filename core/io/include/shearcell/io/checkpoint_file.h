// Checkpoints: a Snapshot in its own HDF5 file, replaced atomically (temporary file,
// fsync, rename) so that a crash leaves the previous checkpoint intact. A checkpoint may
// also carry the run analysis's contact-force accumulator (group /analysis/contact_forces,
// docs/trajectory.md), which is in no trajectory; checkpoints written before it existed
// lack it and still resume.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/contact_force_state.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/observables.h"
#include "shearcell/snapshot.h"

namespace shearcell::io {

/// Writes to checkpoint_temp_path(path), fsyncs, renames over `path`: a failure at any
/// point leaves the previous checkpoint intact. Throws IoError. contact_forces, when given,
/// is stored beside the snapshot (see read_checkpoint_contact_forces).
void write_checkpoint(const std::string& path, const Snapshot& snapshot,
                      const std::string& scene_json,
                      const ContactForceState* contact_forces = nullptr);
/// The temporary a checkpoint is written to before it replaces `path`.
std::string checkpoint_temp_path(const std::string& path);
/// A trajectory was given where a checkpoint was asked for: callers may look for its
/// checkpoint beside it (<trajectory>.ckpt) instead.
class TrajectoryNotCheckpoint : public IoError {
 public:
  using IoError::IoError;
};

/// Throws IoError (missing file, not a checkpoint, corrupt) with a message saying which;
/// TrajectoryNotCheckpoint when the file is a trajectory.
Snapshot read_checkpoint(const std::string& path, std::string* scene_json = nullptr);
/// The contact-force accumulator stored with a checkpoint; nullopt when it has none (written
/// without an analysis, or by a version before it was stored). Throws IoError when the
/// group is there but unreadable or laid out for other histograms.
std::optional<ContactForceState> read_checkpoint_contact_forces(const std::string& path);

/// A trajectory frame as a packing (discs only; springs fresh). frame < 0: the last frame.
Snapshot read_trajectory_frame(const std::string& trajectory_path, std::int64_t frame);

/// The observable records of a trajectory, in order (stage names are not stored: callers
/// take them from the scene's protocol by stage_index). limit < 0: all of them.
std::vector<ObservableRecord> read_trajectory_observables(const std::string& trajectory_path,
                                                          std::int64_t limit = -1);

/// The per-frame elements a trajectory stores ("position", "velocity", ...).
std::vector<std::string> read_trajectory_frame_fields(const std::string& trajectory_path);

/// Visits the first `limit` frames of a trajectory in order (discs and cell; no contacts),
/// reading one at a time: what a resumed run's analysis is fed again.
void read_trajectory_frames(const std::string& trajectory_path, std::int64_t limit,
                            const std::function<void(const Frame&)>& visit);

/// What a trajectory or checkpoint file holds, as text for `shearcell info`.
std::string describe_file(const std::string& path);

}  // namespace shearcell::io

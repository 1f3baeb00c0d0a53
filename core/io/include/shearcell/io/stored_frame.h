// One stored frame of a trajectory with what a viewer draws: the discs, their blocked
// flags, the cell and its Lees-Edwards offset, the contacts of that frame (when the scene
// stored them) and the shear strain of the observable record taken at that step. The
// service's frame route serves it; it reads a file whose writer may still be running.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/io/trajectory_writer.h"
#include "shearcell/snapshot.h"

namespace shearcell::io {

/// The frame index is past the end (or the file holds no frame): a reader's "not found".
class FrameOutOfRange : public IoError {
 public:
  FrameOutOfRange(const std::string& message, std::int64_t frames)
      : IoError(message), frame_count(frames) {}
  std::int64_t frame_count;
};

/// The contacts of one frame (the /contacts rows offset[k] .. offset[k+1]-1).
struct FrameContacts {
  std::vector<std::int32_t> i, j;  ///< row indices into the disc arrays
  std::vector<double> normal_force, tangential_force;
  std::vector<std::uint8_t> sliding;
};

struct StoredFrame {
  std::int64_t index = 0;        ///< 0-based, negative requests resolved
  std::int64_t frame_count = 0;  ///< complete frames in the file when it was read
  std::int64_t step = 0;
  double time = 0;
  Snapshot snapshot;  ///< discs (positions, radii, omega, kind, blocked) and the cell
  bool has_blocked = false;
  std::optional<FrameContacts> contacts;
  /// Strain of the last observable record at or before `step` (none before the first).
  std::optional<double> strain;
  std::int64_t strain_step = -1;  ///< the step of that record
};

/// Reads frame `index` of the trajectory at `path` (-1 = the last complete frame).
/// Throws FrameOutOfRange past the end and IoError when the file cannot be read.
StoredFrame read_stored_frame(const std::string& path, std::int64_t index);

}  // namespace shearcell::io

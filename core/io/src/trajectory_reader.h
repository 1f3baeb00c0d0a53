// Read side of the trajectory layout: what `shearcell info`, packings from a frame and the
// analysis of a resumed run need. Tolerates a live or killed writer's ragged tails by
// counting only rows present in every dataset of a frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "h5_file.h"
#include "shearcell/observables.h"
#include "shearcell/snapshot.h"

namespace shearcell::io {

class TrajectoryReader {
 public:
  /// Throws IoError when the file is missing, not HDF5, or not a shearcell trajectory.
  explicit TrajectoryReader(const std::string& path);

  const H5File& file() const { return file_; }
  std::int64_t disc_count() const { return discs_; }
  std::int64_t frame_count() const { return frames_; }
  std::int64_t observable_count() const { return observables_; }
  std::vector<std::string> frame_fields() const;  ///< per-frame elements present
  bool has_contacts() const;

  /// Discs (time-independent data and frame `index`, negative counts from the end), cell.
  Snapshot frame(std::int64_t index) const;
  std::vector<std::int64_t> frame_steps() const;
  std::vector<double> frame_times() const;
  std::vector<ObservableRecord> observables(std::int64_t limit) const;

 private:
  H5ErrorContext ctx_;
  H5File file_;
  std::int64_t discs_ = 0, frames_ = 0, observables_ = 0;
};

}  // namespace shearcell::io

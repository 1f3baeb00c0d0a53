// Accumulates <v_x>/V in bins of y/L over frames, mergeable across frames.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "shearcell/analysis/analysis_summary.h"

namespace shearcell::analysis {

class VelocityProfileBins {
 public:
  explicit VelocityProfileBins(std::size_t bins = 20);
  /// y_over_l outside [0, 1] is ignored (a disc beyond the walls has no place in the profile).
  void add(double y_over_l, double vx_over_v);
  void add_frame_count(std::int64_t frames) { frames_ += frames; }
  void merge(const VelocityProfileBins& other);
  std::size_t bins() const { return sum_.size(); }
  std::int64_t frames() const { return frames_; }
  /// Bins holding samples: centre of y/L and mean vx/V.
  VelocityProfile profile() const;

 private:
  std::vector<double> sum_;
  std::vector<std::int64_t> count_;
  std::int64_t frames_ = 0;
};

}  // namespace shearcell::analysis

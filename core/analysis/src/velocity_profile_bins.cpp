#include "shearcell/analysis/velocity_profile_bins.h"

#include <cmath>

namespace shearcell::analysis {

VelocityProfileBins::VelocityProfileBins(std::size_t bins)
    : sum_(bins == 0 ? 1 : bins, 0.0), count_(bins == 0 ? 1 : bins, 0) {}

void VelocityProfileBins::add(double y_over_l, double vx_over_v) {
  if (!(y_over_l >= 0.0 && y_over_l <= 1.0) || !std::isfinite(vx_over_v)) return;
  auto bin = static_cast<std::size_t>(y_over_l * static_cast<double>(sum_.size()));
  if (bin >= sum_.size()) bin = sum_.size() - 1;  // y/L == 1 exactly
  sum_[bin] += vx_over_v;
  ++count_[bin];
}

void VelocityProfileBins::merge(const VelocityProfileBins& other) {
  if (other.sum_.size() != sum_.size()) return;  // one layout per analysis
  for (std::size_t k = 0; k < sum_.size(); ++k) {
    sum_[k] += other.sum_[k];
    count_[k] += other.count_[k];
  }
  frames_ += other.frames_;
}

VelocityProfile VelocityProfileBins::profile() const {
  VelocityProfile p;
  p.frames = frames_;
  const double width = 1.0 / static_cast<double>(sum_.size());
  for (std::size_t k = 0; k < sum_.size(); ++k) {
    if (count_[k] == 0) continue;
    p.y_over_l.push_back((static_cast<double>(k) + 0.5) * width);
    p.vx_over_v.push_back(sum_[k] / static_cast<double>(count_[k]));
  }
  return p;
}

}  // namespace shearcell::analysis

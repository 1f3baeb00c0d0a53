#include "shearcell/analysis/force_histogram.h"

#include <cmath>
#include <stdexcept>

namespace shearcell::analysis {
namespace {
constexpr double kDecadesPerBin = 4.0 / ForceHistogram::kLogBins;  // log10 span of [1e-4, 1)
constexpr double kLinearMax = 1.0 + ForceHistogram::kLinearBins * ForceHistogram::kLinearWidth;
}  // namespace

void ForceHistogram::add(double x) {
  ++total_;
  if (!(x >= kLogMin) || !(x < kLinearMax)) return;  // NaN falls out here too
  std::size_t bin;
  if (x < 1.0) {
    const double u = (std::log10(x) + 4.0) / kDecadesPerBin;
    bin = static_cast<std::size_t>(std::floor(u));
    if (bin >= static_cast<std::size_t>(kLogBins)) bin = kLogBins - 1;  // rounding near 1
  } else {
    bin = kLogBins + static_cast<std::size_t>(std::floor((x - 1.0) / kLinearWidth));
    if (bin >= kBins) bin = kBins - 1;
  }
  ++counts_[bin];
}

bool ForceHistogram::add_normalised(std::span<const double> magnitudes) {
  if (magnitudes.empty()) return false;
  double sum = 0;
  for (double f : magnitudes) sum += std::abs(f);
  const double mean = sum / static_cast<double>(magnitudes.size());
  if (!(mean > 0) || !std::isfinite(mean)) {
    if (mean == 0) ++zero_records_;
    return false;
  }
  for (double f : magnitudes) add(std::abs(f) / mean);
  ++records_;
  return true;
}

void ForceHistogram::merge(const ForceHistogram& other) {
  for (std::size_t k = 0; k < kBins; ++k) counts_[k] += other.counts_[k];
  total_ += other.total_;
  records_ += other.records_;
  zero_records_ += other.zero_records_;
}

ForceHistogram ForceHistogram::from_counts(std::span<const std::int64_t, kBins> counts,
                                           std::int64_t total, std::int64_t records,
                                           std::int64_t zero_records) {
  ForceHistogram h;
  std::int64_t binned = 0;
  for (std::size_t k = 0; k < kBins; ++k) {
    if (counts[k] < 0) throw std::invalid_argument("negative force histogram count");
    h.counts_[k] = counts[k];
    binned += counts[k];
  }
  if (total < binned || records < 0 || zero_records < 0)
    throw std::invalid_argument("force histogram totals inconsistent with its counts");
  h.total_ = total;
  h.records_ = records;
  h.zero_records_ = zero_records;
  return h;
}

double ForceHistogram::lower_edge(std::size_t bin) {
  if (bin < static_cast<std::size_t>(kLogBins)) {
    return std::pow(10.0, -4.0 + static_cast<double>(bin) * kDecadesPerBin);
  }
  return 1.0 + static_cast<double>(bin - kLogBins) * kLinearWidth;
}

double ForceHistogram::upper_edge(std::size_t bin) {
  if (bin + 1 == static_cast<std::size_t>(kLogBins)) return 1.0;  // exact, not 10^-1e-16
  return lower_edge(bin + 1);
}

double ForceHistogram::center(std::size_t bin) {
  if (bin < static_cast<std::size_t>(kLogBins)) return std::sqrt(lower_edge(bin) * upper_edge(bin));
  return 0.5 * (lower_edge(bin) + upper_edge(bin));
}

double ForceHistogram::density(std::size_t bin) const {
  if (total_ == 0) return 0;
  return static_cast<double>(counts_[bin]) /
         (static_cast<double>(total_) * (upper_edge(bin) - lower_edge(bin)));
}

}  // namespace shearcell::analysis

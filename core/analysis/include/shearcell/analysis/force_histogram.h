// Counts of x = f/<f> for one kind of contact force, binned so that both fitted laws are
// unbiased by the binning: logarithmic bins below the mean (P ~ x^alpha averages over a
// log bin to a constant times its geometric centre's value) and equal-width bins above
// it (exp(-beta x) averages over equal bins to a constant times the centre's value).
// A fixed layout lets histograms of different output steps be merged by adding counts.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace shearcell::analysis {

class ForceHistogram {
 public:
  static constexpr int kLogBins = 40;  ///< [1e-4, 1): 10 per decade
  static constexpr double kLogMin = 1e-4;
  static constexpr int kLinearBins = 60;  ///< [1, 16): width 0.25
  static constexpr double kLinearWidth = 0.25;
  static constexpr std::size_t kBins = kLogBins + kLinearBins;

  /// x = f/<f> already normalised; x < 1e-4 (zeros too) and x >= 16 are counted in the
  /// total but in no bin.
  void add(double x);
  /// Adds |f_k| / mean|f| for one output step; does nothing (returns false) when the mean
  /// is zero or not finite, e.g. rolling torques of a scene without rolling resistance.
  bool add_normalised(std::span<const double> magnitudes);
  void merge(const ForceHistogram& other);
  /// A histogram with exactly these contents (the accessors below of another one), for
  /// checkpoints. Throws std::invalid_argument on negative numbers or more binned samples
  /// than the total.
  static ForceHistogram from_counts(std::span<const std::int64_t, kBins> counts, std::int64_t total,
                                    std::int64_t records, std::int64_t zero_records);

  static double lower_edge(std::size_t bin);
  static double upper_edge(std::size_t bin);
  /// Geometric centre of a log bin, arithmetic centre of a linear one.
  static double center(std::size_t bin);

  std::int64_t count(std::size_t bin) const { return counts_[bin]; }
  std::int64_t total() const { return total_; }  ///< every sample, binned or not
  std::int64_t records() const { return records_; }
  /// Output steps whose contacts all had zero magnitude (left out, see add_normalised).
  std::int64_t zero_records() const { return zero_records_; }
  /// Probability density of bin: count / (total x width).
  double density(std::size_t bin) const;

 private:
  std::array<std::int64_t, kBins> counts_{};
  std::int64_t total_ = 0;
  std::int64_t records_ = 0;
  std::int64_t zero_records_ = 0;
};

}  // namespace shearcell::analysis

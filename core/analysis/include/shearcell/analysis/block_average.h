// Flyvbjerg-Petersen block averaging (J. Chem. Phys. 91, 461 (1989)): the standard error
// of the mean of a correlated series, read where the blocked estimate stops growing.
// The plateau is chosen by the criterion of Lee, Needs and Drummond (PRB 83, 064102
// (2011)): the smallest block size B = 2^m with B^3 > 2 N (SEM_m / SEM_0)^4.
#pragma once

#include <cstdint>
#include <span>

namespace shearcell::analysis {

/// A mean with its error bar: 3 standard errors of the mean from block averaging over
/// correlated samples (the paper's convention), and the series' own standard deviation.
struct Estimate {
  double mean = 0;
  double error = 0;   ///< 3 x standard error of the mean (block averaged)
  double stddev = 0;  ///< of the samples themselves
  std::int64_t samples = 0;
};

/// What the blocking analysis of one series found.
struct BlockAverage {
  double mean = 0;
  double stddev = 0;        ///< sample standard deviation (n - 1)
  double sem = 0;           ///< standard error of the mean at the chosen blocking level
  double sem_naive = 0;     ///< stddev / sqrt(n): right only for uncorrelated samples
  double inefficiency = 1;  ///< (sem / sem_naive)^2, >= 1: samples per independent sample
  int level = 0;            ///< blocking level used (block size 2^level)
  bool plateau = false;     ///< false: no level met the criterion; sem is the largest seen
  std::int64_t samples = 0;

  /// The paper's error bar: 3 x sem. NaN fields where n < 2 (no spread to speak of).
  Estimate estimate() const { return {mean, 3.0 * sem, stddev, samples}; }
};

/// Needs n >= 2 for a standard error; with n < 2 sem and stddev are NaN.
BlockAverage block_average(std::span<const double> series);

}  // namespace shearcell::analysis

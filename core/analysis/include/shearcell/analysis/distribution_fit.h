// The paper's fit of the force distributions: P(x) ~ x^alpha for x < 1 and
// P(x) ~ exp(beta (1 - x)) for x > 1 (x = f/<f>), each a weighted straight line through
// log P (against log x, resp. x) with Poisson errors sigma(log P) = 1/sqrt(count). The
// errors are scaled by sqrt(chi^2/dof) when that exceeds 1, since real distributions are
// not exactly these laws and the bare Poisson errors would then be too small.
#pragma once

#include <cstdint>

#include "shearcell/analysis/analysis_summary.h"
#include "shearcell/analysis/force_histogram.h"

namespace shearcell::analysis {

struct DistributionFitOptions {
  double alpha_x_min = 0.02;   ///< power law fitted over bins inside [alpha_x_min, 1]
  double beta_x_max = 16;      ///< exponential fitted over bins inside [1, beta_x_max]
  std::int64_t min_count = 5;  ///< bins with fewer samples are left out of the fits
};

/// Bins with samples become x / density; alpha and beta NaN (with reason) when fewer than
/// 3 bins qualify for a fit.
Distribution fit_distribution(const ForceHistogram& histogram,
                              const DistributionFitOptions& options = {});

}  // namespace shearcell::analysis

// Straight-line least squares y = intercept + slope x, weighted by 1/sigma^2 when sigma is
// given, with the parameter errors of the fit. Shared by the critical-state detector (is
// there a trend?), the force-distribution exponents (log P against x or log x) and the
// transient hardness.
#pragma once

#include <span>

namespace shearcell::analysis {

struct LinearFit {
  bool ok = false;  ///< false: fewer than 2 points or no spread in x
  double intercept = 0, slope = 0;
  /// 1-sigma errors: from sigma when given, else from the scatter (s^2 = chi^2 / (n - 2)).
  double intercept_error = 0, slope_error = 0;
  double chi2 = 0;    ///< sum of squared (weighted) residuals
  int dof = 0;        ///< n - 2
  double x_mean = 0;  ///< weighted mean of x (slope and intercept errors are uncorrelated there)
};

/// sigma empty: unweighted. Otherwise sigma.size() == x.size(), every sigma > 0.
LinearFit fit_line(std::span<const double> x, std::span<const double> y,
                   std::span<const double> sigma = {});

}  // namespace shearcell::analysis

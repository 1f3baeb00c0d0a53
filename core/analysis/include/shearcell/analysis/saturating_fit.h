// mu*(x) = A - B exp(-C x): the paper's fit of the critical-state friction against the
// rotation threshold mu_c (0.292(1) - 0.043(1) exp(-12(1) mu_c)), used by sweeps.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shearcell::analysis {

/// mu*(x) = A - B exp(-C x), weighted least squares (Levenberg-Marquardt).
struct SaturatingFit {
  bool converged = false;
  double a = 0, b = 0, c = 0;
  /// 1-sigma from the covariance; scaled by chi^2/dof when no sigma is known; NaN when
  /// they cannot be estimated (3 points without sigma).
  double a_error = 0, b_error = 0, c_error = 0;
  double chi2 = 0;      ///< weighted (unit weights without sigma)
  int dof = 0;          ///< points - 3
  std::string message;  ///< why it failed, or notes on a success
};

/// sigma: one per point, all > 0; or empty / all zero for "unknown" (unit weights, errors
/// scaled by the reduced chi^2). Never throws; failures say why in message.
SaturatingFit fit_saturating_exponential(const std::vector<double>& x, const std::vector<double>& y,
                                         const std::vector<double>& sigma);

/// {"converged","a","b","c","a_error","b_error","c_error","chi2","dof","message"}; non-finite
/// numbers become null.
nlohmann::json to_json(const SaturatingFit& fit);

}  // namespace shearcell::analysis

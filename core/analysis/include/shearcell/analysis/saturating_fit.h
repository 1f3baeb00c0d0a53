// mu*(x) = A - B exp(-C x): the paper's fit of the critical-state friction against the
// rotation threshold mu_c (0.292(1) - 0.043(1) exp(-12(1) mu_c)), used by sweeps.
//
// Bounded weighted least squares: A > 0, 0 <= B <= A, and C within
// [0.1 / (x range), 20 / (smallest gap between distinct x)]: below that range the curve is
// a straight line over the data, above it the exponential has died out between the first
// two values, and in both cases B and C cannot be told apart. For a fixed C the model is
// linear in A and B, solved exactly under the bounds; chi^2(C) is then minimised over the
// range (log grid, then golden section). A fit is converged only with the optimum strictly
// inside every bound and an invertible covariance; then the errors come from it.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shearcell::analysis {

struct SaturatingFit {
  bool converged = false;
  double a = 0, b = 0, c = 0;
  /// 1-sigma from the covariance (J^T W J)^-1; scaled by chi^2/dof when no sigma is known.
  double a_error = 0, b_error = 0, c_error = 0;
  double chi2 = 0;              ///< weighted (unit weights without sigma)
  int dof = 0;                  ///< points - 3
  double reduced_chi2 = 0;      ///< chi2 / dof: ~1 for a model that fits within the error bars
  double c_min = 0, c_max = 0;  ///< the range C was searched in
  std::string message;          ///< why it is not converged, or notes on a success
};

/// Fewest points fitted: 3 parameters and one degree of freedom for the goodness of fit.
inline constexpr int kSaturatingFitMinPoints = 4;

/// sigma: one standard deviation per point, all > 0; or empty / all zero for "unknown"
/// (unit weights, errors scaled by the reduced chi^2). Never throws; a fit that is not
/// converged says why in message and must not be drawn.
SaturatingFit fit_saturating_exponential(const std::vector<double>& x, const std::vector<double>& y,
                                         const std::vector<double>& sigma);

/// {"converged","a","b","c","a_error","b_error","c_error","chi2","dof","reduced_chi2",
/// "c_range","message"}; non-finite numbers become null.
nlohmann::json to_json(const SaturatingFit& fit);

}  // namespace shearcell::analysis

#include "shearcell/analysis/linear_fit.h"

#include <cmath>

namespace shearcell::analysis {

LinearFit fit_line(std::span<const double> x, std::span<const double> y,
                   std::span<const double> sigma) {
  LinearFit out;
  const std::size_t n = x.size();
  const bool weighted = !sigma.empty();
  if (n < 2 || y.size() != n || (weighted && sigma.size() != n)) return out;
  auto weight = [&](std::size_t k) { return weighted ? 1.0 / (sigma[k] * sigma[k]) : 1.0; };
  double sw = 0, swx = 0, swy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double w = weight(k);
    sw += w;
    swx += w * x[k];
    swy += w * y[k];
  }
  // Centred sums: x may be strains near 1 with spreads of 1e-3.
  const double xm = swx / sw, ym = swy / sw;
  double sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double w = weight(k), dx = x[k] - xm;
    sxx += w * dx * dx;
    sxy += w * dx * (y[k] - ym);
  }
  if (!(sxx > 0)) return out;
  out.ok = true;
  out.x_mean = xm;
  out.slope = sxy / sxx;
  out.intercept = ym - out.slope * xm;
  double chi2 = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = y[k] - out.intercept - out.slope * x[k];
    chi2 += weight(k) * r * r;
  }
  out.chi2 = chi2;
  out.dof = static_cast<int>(n) - 2;
  // Known sigma: covariance (J^T W J)^-1. Unknown: scale by the residual variance.
  const double s2 = weighted ? 1.0 : (out.dof > 0 ? chi2 / out.dof : 0.0);
  out.slope_error = std::sqrt(s2 / sxx);
  out.intercept_error = std::sqrt(s2 * (1.0 / sw + xm * xm / sxx));
  return out;
}

}  // namespace shearcell::analysis

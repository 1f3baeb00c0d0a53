#include "shearcell/analysis/distribution_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "shearcell/analysis/linear_fit.h"

namespace shearcell::analysis {
namespace {

struct Exponent {
  double value, error;
};

/// Weighted line through (u, log P) with sigma = 1/sqrt(count); slope and its error,
/// the error scaled up by sqrt(chi^2/dof) when the law fits worse than Poisson noise.
bool fit_log_density(const std::vector<double>& u, const std::vector<double>& log_p,
                     const std::vector<double>& sigma, Exponent& out) {
  if (u.size() < 3) return false;
  const LinearFit fit = fit_line(u, log_p, sigma);
  if (!fit.ok) return false;
  const double scale = fit.dof > 0 ? std::max(1.0, fit.chi2 / fit.dof) : 1.0;
  out = {fit.slope, fit.slope_error * std::sqrt(scale)};
  return true;
}

}  // namespace

Distribution fit_distribution(const ForceHistogram& h, const DistributionFitOptions& options) {
  Distribution d;
  d.samples = h.total();
  d.records = h.records();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  d.alpha = d.alpha_error = d.beta = d.beta_error = nan;
  std::vector<double> lu, ly, ls, eu, ey, es;
  for (std::size_t k = 0; k < ForceHistogram::kBins; ++k) {
    const std::int64_t c = h.count(k);
    if (c == 0) continue;
    const double x = ForceHistogram::center(k), p = h.density(k);
    d.bin_centers.push_back(x);
    d.density.push_back(p);
    if (c < options.min_count) continue;
    const double sigma = 1.0 / std::sqrt(static_cast<double>(c));
    const double lo = ForceHistogram::lower_edge(k), hi = ForceHistogram::upper_edge(k);
    if (hi <= 1.0 && lo >= options.alpha_x_min * (1 - 1e-12)) {
      lu.push_back(std::log(x));
      ly.push_back(std::log(p));
      ls.push_back(sigma);
    } else if (lo >= 1.0 && hi <= options.beta_x_max * (1 + 1e-12)) {
      eu.push_back(x);
      ey.push_back(std::log(p));
      es.push_back(sigma);
    }
  }
  if (d.samples == 0) {
    d.reason =
        h.zero_records() > 0
            ? "all " + std::to_string(h.zero_records()) +
                  " output steps had only zero values (the law is not in the scene, or nothing "
                  "loads it: a rotation threshold that blocks every disc in contact keeps the "
                  "rolling springs at rest)"
            : "no contacts recorded";
    return d;
  }
  Exponent e{};
  if (fit_log_density(lu, ly, ls, e)) {
    d.alpha = e.value;
    d.alpha_error = e.error;
  } else {
    d.reason = "too few populated bins below the mean for alpha";
  }
  // log P = const + beta (1 - x): beta is minus the slope against x.
  if (fit_log_density(eu, ey, es, e)) {
    d.beta = -e.value;
    d.beta_error = e.error;
  } else {
    d.reason += std::string(d.reason.empty() ? "" : "; ") +
                "too few populated bins above the mean for beta";
  }
  return d;
}

}  // namespace shearcell::analysis

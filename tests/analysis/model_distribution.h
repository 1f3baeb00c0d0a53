// The paper's model of the force distributions, to sample from: density C x^alpha on
// (0, 1) and C exp(beta (1 - x)) on (1, inf), continuous at 1.
#pragma once

#include <cmath>
#include <random>

namespace shearcell::analysis::testing {

struct ModelDistribution {
  double alpha, beta;

  /// Its mean is 1 (so that x = f/<f> is self-consistent) only for
  /// beta = sqrt((alpha + 1)(alpha + 2)).
  static ModelDistribution with_unit_mean(double alpha) {
    return {alpha, std::sqrt((alpha + 1) * (alpha + 2))};
  }

  /// Inverse transform: the power-law part carries weight 1/(1+alpha) : 1/beta.
  template <class Rng>
  double sample(Rng& rng) const {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double w_low = 1.0 / (alpha + 1), w_high = 1.0 / beta;
    const double v = u(rng) * (w_low + w_high);
    if (v < w_low) return std::pow(v / w_low, 1.0 / (alpha + 1));
    return 1.0 + std::exponential_distribution<double>(beta)(rng);
  }
};

}  // namespace shearcell::analysis::testing

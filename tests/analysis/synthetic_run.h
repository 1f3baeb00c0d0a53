// Synthetic shear records for the analysis tests: e, p, q and the averaged observables as
// functions of strain plus AR(1) noise, so that the detector meets correlated samples as
// in a real run.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "shearcell/observables.h"

namespace shearcell::analysis::testing {

struct SyntheticSeries {
  std::function<double(double)> e, p, q;  ///< noise-free value at a strain
  double noise = 0.01;                    ///< stationary standard deviation of the noise
  double phi = 0.5;                       ///< AR(1) coefficient of the noise
};

inline std::vector<ObservableRecord> synthetic_records(const SyntheticSeries& s, int count,
                                                       double strain_end, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const double innovation = s.noise * std::sqrt(1 - s.phi * s.phi);
  double ne = 0, np = 0, nq = 0;
  std::vector<ObservableRecord> out;
  for (int k = 0; k < count; ++k) {
    ne = s.phi * ne + innovation * g(rng);
    np = s.phi * np + innovation * g(rng);
    nq = s.phi * nq + innovation * g(rng);
    ObservableRecord r;
    r.stage = "shear";
    r.step = k;
    r.strain = strain_end * (k + 1) / count;
    r.void_ratio = s.e(r.strain) + ne;
    r.p = s.p(r.strain) + np;
    r.q = s.q(r.strain) + nq;
    r.q_over_p = r.q / r.p;
    r.mu_star = r.q_over_p;
    out.push_back(r);
  }
  return out;
}

}  // namespace shearcell::analysis::testing

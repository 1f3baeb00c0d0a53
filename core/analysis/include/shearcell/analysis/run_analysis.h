// The paper's analysis of a run (physics.md "Observables"): the critical-state window,
// averages with error bars, force distributions with their exponents, velocity profile.
// Fed during the run by the caller (CLI, service); finish() may be called at any time.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shearcell/observables.h"
#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"

namespace shearcell::analysis {

/// A mean with its error bar: 3 standard errors of the mean from block averaging over
/// correlated samples (the paper's convention), and the series' own standard deviation.
struct Estimate {
  double mean = 0;
  double error = 0;   ///< 3 x standard error of the mean (block averaged)
  double stddev = 0;  ///< of the samples themselves
  std::int64_t samples = 0;
};

struct CriticalStateWindow {
  bool reached = false;
  double strain_begin = 0, strain_end = 0;
  std::int64_t records = 0;
  std::string reason;  ///< why it was (not) reached, for users
};

/// P(f/<f>) with P ~ x^alpha below the mean and exp(beta (1 - x)) above.
struct Distribution {
  std::vector<double> bin_centers, density;  ///< x = f/<f>
  double alpha = 0, alpha_error = 0, beta = 0, beta_error = 0;
  std::int64_t samples = 0;
};

struct VelocityProfile {
  std::vector<double> y_over_l, vx_over_v;  ///< <v_x>(y)/V against y/L_z
};

struct AnalysisSummary {
  CriticalStateWindow window;
  std::map<std::string, Estimate> averages;  ///< mu_star, mu_star_bulk, q_over_p, coordination, ...
  Distribution normal_force, tangential_force, rolling_torque;
  VelocityProfile velocity_profile;
  double transient_hardness = 0;  ///< slope d(q/p)/d(strain) before the peak
  double peak_q_over_p = 0;
};

class RunAnalysis {
 public:
  RunAnalysis();
  ~RunAnalysis();
  void add_record(const ObservableRecord& record);  ///< every record of the run
  void add_contact_forces(const ObservableRecord& record, const std::vector<ContactForce>& f);
  void add_frame(const Frame& frame, const ObservableRecord& last_record);
  /// Shear records seen so far; the service answers 409 for analysis until this is > 0.
  double sheared_strain() const;
  AnalysisSummary finish() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

nlohmann::json to_json(const AnalysisSummary& summary);

/// mu*(x) = A - B exp(-C x), weighted least squares (Levenberg-Marquardt).
struct SaturatingFit {
  bool converged = false;
  double a = 0, b = 0, c = 0;
  double a_error = 0, b_error = 0, c_error = 0;  ///< 1-sigma from the covariance
  std::string message;
};
SaturatingFit fit_saturating_exponential(const std::vector<double>& x,
                                         const std::vector<double>& y,
                                         const std::vector<double>& sigma);

}  // namespace shearcell::analysis

// What the analysis of a run reports (physics.md "Observables"), and its JSON form, which
// is the body of GET /v1/jobs/{id}/analysis and of `shearcell analyse`.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shearcell/analysis/block_average.h"

namespace shearcell::analysis {

/// One series' stationarity tests over a window (critical_state_detector.h).
struct StationarityTest {
  std::string observable;  ///< void_ratio, p or q_over_p
  /// The noise, from the reference window (the shortest, at the end of the run).
  double sigma = 0;         ///< standard deviation of one record about a line
  double inefficiency = 1;  ///< records per independent record (block averaging)
  std::int64_t reference_records = 0;
  int dof = 0;  ///< of the t tests: independent records of the reference - 2
  /// Slope against strain over the window, its standard error and two-sided p-value.
  double slope = 0, slope_error = 0, slope_p = 1;
  /// Mean of the second half of the window minus that of the first, error and p-value.
  double half_difference = 0, half_difference_error = 0, half_p = 1;
  /// Slope over the first half of the window (a window centred on a peak has none overall).
  double first_half_slope = 0, first_half_slope_error = 0, first_half_slope_p = 1;
  bool passed = false;  ///< all p-values >= alpha (NaN p: too few independent records)
};

/// What ended a shear stage with until.critical_state.
enum class StageEnd {
  not_yet,         ///< still shearing, or not asked (JSON null)
  critical_state,  ///< the detector, with mu*'s error bar within mu_star_error when set
  strain_cap,      ///< the cap was sheared without that
};
/// "critical_state", "strain_cap", or nullptr for not_yet.
const char* stage_end_name(StageEnd end);

struct CriticalStateWindow {
  bool reached = false;
  double strain_begin = 0, strain_end = 0;
  std::int64_t records = 0;
  std::string reason;            ///< why it was (not) reached, for users
  std::int64_t begin_index = 0;  ///< first record of the window among the shear records
  double sheared_strain = 0;     ///< strain sheared so far (the detector's input)
  double alpha = 0;              ///< level of each test
  /// With until.critical_state, what ended the shear (the summary's until.ended_by).
  StageEnd ended_by = StageEnd::not_yet;
  std::optional<double> strain_cap;
  std::optional<double> mu_star_error;  ///< until.mu_star_error, the target
  /// mu*'s error bar over the window (3 standard errors) when mu_star_error is set and the
  /// window reached.
  std::optional<double> mu_star_window_error;
  /// The tests of the window when reached, else of the shortest window tried (empty when
  /// the run is too short for any window).
  std::vector<StationarityTest> tests;
};

/// P(f/<f>) with P ~ x^alpha below the mean and exp(beta (1 - x)) above.
/// x = f / <f>, <f> the mean over the contacts of the same output step.
struct Distribution {
  std::vector<double> bin_centers, density;  ///< x = f/<f>; only bins holding samples
  /// NaN where the fit was impossible (reason says why).
  double alpha = 0, alpha_error = 0, beta = 0, beta_error = 0;
  std::int64_t samples = 0;  ///< contacts
  std::int64_t records = 0;  ///< output steps they came from
  std::string over;          ///< "critical_state" or "all_shear" (window not reached)
  std::string reason;        ///< empty when both fits succeeded
};

struct VelocityProfile {
  std::vector<double> y_over_l, vx_over_v;  ///< <v_x>(y)/V against y/L_z
  std::int64_t frames = 0;
  std::string over;  ///< "critical_state" or "all_shear"
  /// A line through the profile: slope 1 is the imposed shear; below 1 the wall layers
  /// slip. NaN with fewer than 2 bins.
  double slope = 0, residual = 0;  ///< residual: rms distance of the bins from the line
  bool homogeneous = false;        ///< slope and residual within AnalysisOptions' tolerances
  std::string reason;              ///< why it is not homogeneous
};

struct AnalysisSummary {
  CriticalStateWindow window;
  /// mu_star, mu_star_bulk, q_over_p, coordination, ... over the critical-state window;
  /// empty while it is not reached (window.reason says why).
  std::map<std::string, Estimate> averages;
  /// The last record before the first shear stage (the prepared packing): coordination in
  /// each counting, solid fraction, stress ratio, anisotropy. Empty without one.
  std::map<std::string, double> before_shear;
  Distribution normal_force, tangential_force, rolling_torque;
  VelocityProfile velocity_profile;
  /// Walls: <Delta x>(y) / Delta x_top between successive frames (the paper's mean net
  /// translation), in the same fields (vx_over_v holds Delta x / Delta x_top). Homogeneity
  /// is judged on it when it has frames; velocity_profile then repeats the verdict.
  VelocityProfile translation_profile;
  double transient_hardness = 0;  ///< slope d(q/p)/d(strain) before the peak; NaN if unknown
  double peak_q_over_p = 0;       ///< NaN without shear records
  std::string transient_reason;   ///< set when transient_hardness is NaN
};

/// Never writes NaN or infinity: such numbers become null (with a reason beside them).
nlohmann::json to_json(const AnalysisSummary& summary);

}  // namespace shearcell::analysis

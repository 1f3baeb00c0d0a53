// The critical state (paper eq. csmathdef): the longest strain window, running to the end
// of the shear, over which the void ratio e, the mean stress p and the stress ratio q/p are
// stationary.
//
// The test (core/analysis/README.md "Critical state" gives the measured false-alarm and
// detection rates). The noise of each series is measured once, over the reference window
// (the last half of the run, at least min_window_strain): the scatter sigma of
// the records about a straight line and its statistical inefficiency tau (records per
// independent record, from block averaging). A candidate window of n records passes when,
// for each of e, p, q/p, neither of two Student-t tests with n_ref / tau - 2 degrees of
// freedom rejects at level alpha:
//   - slope: the least-squares slope against strain over SE = sigma sqrt(tau / Sxx);
//   - halves: the mean of the second half minus that of the first over
//     SE = sigma sqrt(tau (1/n1 + 1/n2)), which catches a transient at the start of the
//     window that a straight line through the whole window would average away;
//   - first-half slope: as the slope, over the first half only (a window centred on a
//     peak has neither a slope nor unequal halves).
// The window is the earliest start (the longest window) that passes, and does not start
// before q/p first reaches its reference-window mean less three times one record's
// scatter: the low part of the loading ramp is left out (noise may put a record of the
// ramp's top above that level).
#pragma once

#include <cstdint>
#include <span>

#include "shearcell/analysis/analysis_summary.h"
#include "shearcell/observables.h"

namespace shearcell::analysis {

struct CriticalStateOptions {
  double min_window_strain = 0.3;  ///< shortest window, in strain
  std::int64_t min_records = 40;   ///< shortest window, in records
  /// The reference window is the last max(min_window_strain, this fraction of the run).
  double reference_fraction = 0.5;
  /// Fewer independent records in the reference window: the run cannot be judged yet.
  int min_independent = 6;
  /// Two-sided level of each of the 9 tests (3 series x 3 tests); a stationary window is
  /// rejected at most ~9 alpha of the time (README: measured rates).
  double alpha = 0.001;
  int max_candidates = 200;  ///< window starts tried (evenly spaced over the records)
};

/// records: the shear records of the run, in order (stage == "shear"); sheared_strain:
/// the strain sheared up to the last of them. The window, when reached, is the earliest
/// start from which no test rejects; window.tests holds the tests of that window, or, when
/// none passes, of the shortest window (the one closest to stationary).
CriticalStateWindow detect_critical_state(std::span<const ObservableRecord> records,
                                          double sheared_strain,
                                          const CriticalStateOptions& options = {});

/// Two-sided p-value of Student's t with an integer number of degrees of freedom (exact,
/// Abramowitz & Stegun 26.7.3-4).
double student_t_two_sided_p(double t, int dof);

}  // namespace shearcell::analysis

// The critical state (paper eq. csmathdef): the strain window, running to the end of the
// shear, over which the void ratio e, the mean stress p and the deviator q show no
// significant trend.
//
// Why a t-test on the slope and not "|slope x window| < k SEM": for a trend-free series of
// n independent samples the fitted change over the window has a spread of sqrt(12) SEM,
// so any k of 2-3 would reject a true plateau most of the time. The t statistic is
// slope / SE(slope), with SE(slope) inflated by the statistical inefficiency of the
// residuals (block averaging) and the degrees of freedom cut to n / inefficiency - 2.
#pragma once

#include <cstdint>
#include <span>

#include "shearcell/analysis/analysis_summary.h"
#include "shearcell/observables.h"

namespace shearcell::analysis {

struct CriticalStateOptions {
  std::int64_t min_records = 20;     ///< shortest window, in records
  double min_window_fraction = 0.1;  ///< shortest window, as a fraction of the sheared strain
  double min_window_strain = 0.05;   ///< shortest window, in strain
  /// A trend is significant when |t| exceeds the Student-t quantile matching this many
  /// Gaussian standard deviations (two-sided; 3 -> p = 0.0027).
  double significance_sigmas = 3.0;
  int max_candidates = 200;  ///< window starts tried (evenly spaced over the records)
};

/// records: the shear records of the run, in order (stage == "shear"); sheared_strain:
/// the strain sheared up to the last of them. The window, when reached, is the earliest
/// start from which neither the whole remaining window nor its first half shows a
/// significant trend in e, p or q.
CriticalStateWindow detect_critical_state(std::span<const ObservableRecord> records,
                                          double sheared_strain,
                                          const CriticalStateOptions& options = {});

}  // namespace shearcell::analysis

// The paper's analysis of a run (physics.md "Observables"): the critical-state window,
// averages with error bars, force distributions with their exponents, velocity profile.
// Fed during the run by the caller (CLI, service); finish() may be called at any time.
//
// Memory: the shear records are kept (one ObservableRecord each, a few hundred bytes);
// contact forces and frames are reduced on arrival to one histogram / profile per output
// step, kept in at most AnalysisOptions::max_chunks chunks (strain_chunks.h), i.e. about
// 2.5 KB x max_chunks for the three force histograms whatever the contact count and run
// length. The cost of finish() is dominated by the detector: O(candidates x records).
//
// Thread safety: every member function may be called from any thread; calls are
// serialised by an internal mutex (the service reads finish() while the job feeds it).
//
// Resuming a run: records and frames are in the trajectory and are fed again; the contact
// forces are not, so their accumulator is saved with each checkpoint
// (contact_force_state()) and put back on resume (restore_contact_force_state()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shearcell/analysis/analysis_summary.h"
#include "shearcell/analysis/block_average.h"
#include "shearcell/analysis/critical_state_detector.h"
#include "shearcell/analysis/distribution_fit.h"
#include "shearcell/analysis/force_histogram.h"
#include "shearcell/analysis/saturating_fit.h"
#include "shearcell/contact_force_state.h"
#include "shearcell/observables.h"
#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"

namespace shearcell::analysis {

struct AnalysisOptions {
  CriticalStateOptions critical_state;
  DistributionFitOptions distribution;
  std::size_t velocity_bins = 20;  ///< bins of y/L in the velocity profile
  /// The profile is homogeneous shear when a line through it has |slope - 1| and an rms
  /// residual (both in units of the imposed velocity difference) within these.
  double profile_slope_tolerance = 0.15;
  double profile_residual_tolerance = 0.05;
  std::size_t max_chunks = 256;  ///< per-output-step accumulators kept (see above)
  /// transient hardness: q/p is fitted from the start of shear up to the first record
  /// reaching q0 + fraction (peak - q0); 1 = up to the peak (the paper's "before the peak").
  double hardness_rise_fraction = 1.0;
  /// The shear ends at the critical state (a shear stage's until.critical_state) with this
  /// strain as the cap; the summary then says which ended it. Unset: the strain alone.
  std::optional<double> critical_state_strain_cap;
  /// until.mu_star_error of that stage: it ends only once mu*'s error bar over the
  /// window is at most this.
  std::optional<double> critical_state_mu_star_error;
};

/// The options a run of this scene is analysed with: the defaults, and the strain cap of
/// a shear stage that ends on the critical state.
AnalysisOptions analysis_options_for(const Scene& scene);

/// Names of the critical-state averages: the rows of kScalarObservables (observables.h)
/// marked averaged, in table order.
const std::vector<std::string>& averaged_observables();

/// The contact-force accumulator of a RunAnalysis (shearcell/contact_force_state.h).
using ContactForceState = shearcell::ContactForceState;
static_assert(ContactForceState::kBins == ForceHistogram::kBins,
              "the checkpoint's histogram layout follows ForceHistogram's bins");

class RunAnalysis {
 public:
  RunAnalysis();
  explicit RunAnalysis(const AnalysisOptions& options);
  ~RunAnalysis();
  RunAnalysis(const RunAnalysis&) = delete;
  RunAnalysis& operator=(const RunAnalysis&) = delete;

  void add_record(const ObservableRecord& record);  ///< every record of the run
  /// Contacts of an output step with its record; ignored unless record.stage == "shear".
  void add_contact_forces(const ObservableRecord& record, const std::vector<ContactForce>& f);
  /// Free discs of a frame; ignored unless last_record.stage == "shear" and the shear
  /// velocity V is non-zero. Keyed by last_record.strain.
  void add_frame(const Frame& frame, const ObservableRecord& last_record);
  /// Shear records seen so far; the service answers 409 for analysis until this is > 0.
  /// Measured from the strain of the last non-shear record before the first shear record
  /// (0 when there was none).
  double sheared_strain() const;
  AnalysisSummary finish() const;
  /// Only the critical-state window of finish(): what a stage ending on it asks after each
  /// record (it may end when ended_by is StageEnd::critical_state).
  CriticalStateWindow critical_state() const;

  /// What add_contact_forces() accumulated so far, for a checkpoint.
  ContactForceState contact_force_state() const;
  /// Replaces the contact-force accumulator by a saved one (what add_contact_forces() gave
  /// so far is dropped): a run resumed from a checkpoint restores the state saved with it,
  /// then its force distributions are those of the uninterrupted run. Throws
  /// std::invalid_argument, leaving the accumulator as it was, when the arrays disagree
  /// in length or could not have been produced by contact_force_state().
  void restore_contact_force_state(const ContactForceState& state);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shearcell::analysis

// Wires a running Simulation to its files: trajectory frames and observables (H5MD),
// periodic atomic checkpoints, and the run's analysis. The CLI and the service both
// record runs through this one observer, and forward to their own (progress bar, events).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "shearcell/analysis/run_analysis.h"
#include "shearcell/scene.h"
#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"

namespace shearcell::run {

struct RecorderOptions {
  std::string trajectory_path;  ///< "" = no trajectory
  std::string checkpoint_path;  ///< "" = no checkpoints
  std::string scene_json;       ///< the submitted scene, verbatim (stored in /parameters)
  /// Set when the run resumes a checkpoint: the trajectory is truncated to the cursor's
  /// frames_written / observables_written and appended to, instead of created. The
  /// checkpoint is checkpoint_path's (the one the run resumes from is the one it writes):
  /// with an analysis, the recorder feeds it the trajectory's records and frames up to the
  /// cursor and restores the contact-force histograms stored in that checkpoint.
  std::optional<RunCursor> resume_from;
};

class RunRecorder : public RunObserver {
 public:
  /// downstream and analysis may be null; both must outlive the recorder.
  RunRecorder(const Scene& scene, RecorderOptions options, RunObserver* downstream,
              analysis::RunAnalysis* analysis);
  ~RunRecorder() override;

  void on_start(const RunInfo& info) override;
  void on_progress(const Progress& progress) override;
  void on_observables(const ObservableRecord& record) override;
  void on_frame(const Frame& frame) override;
  void on_checkpoint(const Snapshot& snapshot) override;
  void on_contact_forces(const ObservableRecord& record,
                         const std::vector<ContactForce>& forces) override;
  /// For the analysis's force histograms, or a downstream that reads them.
  bool wants_contact_forces() const override;
  /// The analysis's verdict: true once it declares the critical state, with mu*'s error
  /// bar within the stage's until.mu_star_error when that is set (false without one).
  bool stage_may_end(const ObservableRecord& record) override;
  /// Closes the trajectory (idempotent); throws io::IoError if the last flush failed.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shearcell::run

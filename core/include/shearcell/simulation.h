// The engine's front door: a validated Scene in; progress, observables, frames and
// checkpoints out through an observer; a cancel token honoured between steps.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/observables.h"
#include "shearcell/run_diagnostics.h"
#include "shearcell/scene.h"
#include "shearcell/snapshot.h"

namespace shearcell {

/// Set from any thread; the engine stops at the next step boundary and reports cancelled.
class CancelToken {
 public:
  void request() { flag_.store(true, std::memory_order_relaxed); }
  bool requested() const { return flag_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> flag_{false};
};

struct Progress {
  std::string stage;  ///< kind of the current stage
  int stage_index = 0;
  int stage_count = 0;
  std::int64_t step = 0;         ///< steps of the run so far
  std::int64_t total_steps = 0;  ///< estimate of the whole run (0 when unknown)
  double strain = 0;
  double target_strain = 0;  ///< strain at the end of the protocol's shear stages
  double fraction = 0;       ///< of the whole run, 0..1 (estimate for open-ended stages)
  double sim_time = 0;
  double wall_elapsed_s = 0;
  double steps_per_second = 0;
  double eta_s = -1;  ///< -1 when unknown
};

/// What the engine decided before the first step.
struct RunInfo {
  double t_c = 0;  ///< estimated contact time of the lightest pair
  double dt = 0;   ///< time step in use
  double dt_over_t_c = 0;
  /// The mode with the shortest half period, which dt_fraction divides (physics.md
  /// "Integration"): normal, tangential, rolling or damping ("none" without an estimate).
  std::string time_step_mode;
  double time_step_period = 0;
  double t_tangential = 0, t_rolling = 0;  ///< half periods of the springs; 0 when absent
  double t_damping = 0;                    ///< pi / the fastest damping rate; 0 undamped
  std::int64_t disc_count = 0;             ///< all discs, wall discs included
  std::int64_t free_disc_count = 0;
  std::string contact_laws;  ///< e.g. "hertz+tangential+rolling+threshold"
  /// Choices of the scene that run but deserve a word (each names what to change).
  std::vector<std::string> warnings;
};

/// A numerical or setup failure, as the service's error object.
struct Failure {
  std::string kind;  ///< invalid_scene, numerical_instability, resource_limit, internal
  std::string message;
  std::optional<std::int64_t> step;
  std::optional<std::int64_t> disc;
  std::string hint;
};

/// A frame handed to observers; valid only during the callback.
struct Frame {
  std::int64_t index = 0;
  std::int64_t step = 0;
  double time = 0;
  const DiscState& discs;
  const CellState& cell;
  const std::vector<ContactForce>* contacts = nullptr;  ///< when the scene asks for them
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void on_start(const RunInfo&) {}
  virtual void on_progress(const Progress&) {}
  virtual void on_observables(const ObservableRecord&) {}
  virtual void on_frame(const Frame&) {}
  /// Called on the checkpoint schedule, when a run is cancelled and at its end (state is
  /// consistent), unless wants_snapshots() says no.
  virtual void on_checkpoint(const Snapshot&) {}
  /// False when on_checkpoint would drop the snapshot: the engine then does not build one
  /// (a copy of every disc and spring, a million discs' worth of it at the end of a run).
  virtual bool wants_snapshots() const { return true; }
  /// Over the critical-state analysis: contact forces of output steps in shear stages,
  /// listed only when wants_contact_forces() says so (a million discs' list is 40 MB).
  virtual void on_contact_forces(const ObservableRecord&, const std::vector<ContactForce>&) {}
  virtual bool wants_contact_forces() const { return false; }
  /// Asked after each record of a shear stage with until.critical_state: true ends the
  /// stage at that record. The engine knows no analysis; run::RunRecorder answers from it.
  virtual bool stage_may_end(const ObservableRecord&) { return false; }
};

enum class RunStatus { succeeded, failed, cancelled };
const char* to_string(RunStatus s);

struct RunResult {
  RunStatus status = RunStatus::succeeded;
  std::optional<Failure> failure;
  RunInfo info;
  RunCursor cursor;  ///< where the run stopped
  RunDiagnostics diagnostics;
};

struct EngineOptions {
  /// threads for the step (the list build, the force pass, the integration and the
  /// threshold); 0: chosen from the disc count and how the discs are numbered
  /// (auto_thread_count in worker_team.h: 1 thread where a team would not pay)
  int threads = 1;
  double progress_interval_s = 0.5;  ///< wall seconds between progress callbacks
  bool checkpoint_on_cancel = true;
};

class Simulation {
 public:
  /// Builds the initial state from the scene (generation, walls, time step). Never throws;
  /// a scene the engine cannot set up reports through setup_failure().
  explicit Simulation(const Scene& scene, EngineOptions options = {});
  /// Starts from a prepared packing: the snapshot's discs, springs and cell, with the
  /// protocol (and clock) starting afresh. `fresh_springs` drops the springs (a frame).
  /// Taken by value: a packing passed as a temporary is moved in, not held twice.
  Simulation(const Scene& scene, Snapshot packing, bool fresh_springs, EngineOptions options = {});
  /// Resumes a checkpoint of this same scene exactly where it was taken.
  static std::unique_ptr<Simulation> resume(const Scene& scene, const Snapshot& checkpoint,
                                            EngineOptions options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const std::optional<Failure>& setup_failure() const;
  const RunInfo& info() const;

  /// Runs the protocol from the current cursor to its end, a failure or a cancel.
  RunResult run(RunObserver& observer, const CancelToken& cancel);

  /// Read access for tests and tools.
  const DiscState& discs() const;
  const CellState& cell() const;
  const RunCursor& cursor() const;
  Snapshot snapshot() const;
  /// Observables of the current state, computed now.
  ObservableRecord measure() const;
  /// FNV-1a over every bit of the state: equal hashes mean equal runs.
  std::uint64_t state_hash() const;

 private:
  struct Impl;
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace shearcell

// What an executor needs to run one job, and what it reports back.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/observables.h"
#include "shearcell/scene.h"
#include "shearcell/simulation.h"

namespace shearcell::analysis {
class RunAnalysis;
}  // namespace shearcell::analysis

namespace shearcell::server {

struct JobSpec {
  std::string id;
  Scene scene;             ///< validated
  std::string scene_json;  ///< the scene as submitted (stored in the trajectory)
  std::string job_dir;     ///< trajectory.h5, checkpoint.h5 live here
  /// particles.from_job resolved to that job's final checkpoint (with a frame: its
  /// trajectory); the runner passes it to run::make_simulation as the PackingSource.
  std::string packing_path;
  /// A restarted daemon continues the job from checkpoint.h5 (or from the start).
  bool resume = false;
  /// Observable records the job's event log already holds: after a resume the engine
  /// recomputes some of them, and those are not logged twice. (The analysis of a resumed
  /// job is rebuilt from the trajectory and the checkpoint, as the CLI's: run::RunRecorder.)
  std::int64_t logged_observables = 0;
  /// Limits enforced while the job runs (0 = none): its wall clock, and the job store's
  /// size (store_dir, --max-disk): crossing one fails this job with resource_limit.
  double max_seconds = 0;
  std::uint64_t max_disk = 0;
  std::string store_dir;
};

// clang-tidy 14 reports the implicit members of any struct holding nlohmann::json as
// throwing (json's destructor may allocate); nothing here throws.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct RunOutcome {
  /// interrupted: stopped by a daemon shutdown; the job resumes on the next start.
  enum class Kind { succeeded, failed, cancelled, interrupted };
  Kind kind = Kind::failed;
  std::optional<Failure> failure;
  nlohmann::json summary;  ///< the analysis when shear strain is available, else null
  RunCursor cursor;
};

/// Receives what a running job produces. Called from executor threads.
class JobListener {
 public:
  virtual ~JobListener() = default;
  /// Called before a queued job starts; a failure here fails it without running.
  virtual std::optional<Failure> admit(const std::string& id) = 0;
  /// analysis: the run's, fed by the worker while HTTP threads read it (it is internally
  /// synchronised).
  virtual void on_started(const std::string& id,
                          std::shared_ptr<analysis::RunAnalysis> analysis) = 0;
  virtual void on_progress(const std::string& id, const nlohmann::json& progress) = 0;
  virtual void on_observables(const std::string& id, const nlohmann::json& record) = 0;
  virtual void on_log(const std::string& id, const std::string& line) = 0;
  virtual void on_finished(const std::string& id, const RunOutcome& outcome) = 0;
};

}  // namespace shearcell::server

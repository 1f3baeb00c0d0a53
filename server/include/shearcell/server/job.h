// One job as the service keeps it: what was submitted (fixed at creation), its mutable
// status (under `mutex`), its event log and its own log file.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "shearcell/scene.h"
#include "shearcell/server/durable_file.h"
#include "shearcell/server/event_log.h"
#include "shearcell/server/job_state.h"

namespace shearcell::analysis {
class RunAnalysis;
}  // namespace shearcell::analysis

namespace shearcell::server {

class Job {
 public:
  Job(std::string id_, std::string dir_) : id(std::move(id_)), dir(std::move(dir_)) {}

  const std::string id;
  const std::string dir;

  // Fixed at creation; scene_doc and scene are dropped once the job has finished
  // (release_finished_locked, under mutex) and scene.json is read again when needed.
  nlohmann::json scene_doc;        ///< the scene as submitted
  nlohmann::json kept_scene_name;  ///< the scene's name, kept when scene_doc is released
  Scene scene;
  std::map<std::string, std::string> tags;
  std::string idempotency_key;
  std::string body_hash;
  std::string sweep_id;
  std::string packing_path;  ///< from_job resolved to a checkpoint file
  std::string created_at;
  double created_unix = 0;

  EventLog events;
  AppendFile log_file;

  mutable std::mutex mutex;
  // Guarded by mutex.
  JobState state = JobState::queued;
  std::string started_at, finished_at;
  double started_unix = 0, finished_unix = 0;
  nlohmann::json progress;  ///< service.md progress object (null before the start)
  nlohmann::json error;     ///< {kind, message, step?, hint?} or null
  nlohmann::json summary;   ///< the analysis once finished, or null; read it via summary_locked()
  bool summary_on_disk = false;  ///< summary was dropped from memory: status.json has it
  int resumes = 0;
  bool interrupted = false;  ///< stopped by a shutdown; resumes on the next start
  /// The running job's analysis (RunAnalysis locks itself); null when not running.
  std::shared_ptr<analysis::RunAnalysis> analysis;
  std::chrono::steady_clock::time_point last_progress_event{};

  /// A finished job keeps its status only: the event cache and the scene (the memory of a
  /// job) go, so thousands of stored jobs cost kilobytes each (caller holds mutex).
  void release_finished_locked();
  /// The analysis summary: the copy in memory, or status.json's (caller holds mutex).
  nlohmann::json summary_locked() const;
  /// The scene as submitted: the copy in memory, or scene.json (null if unreadable).
  nlohmann::json scene_document_locked() const;
  /// Parses the stored scene into scene (with the resolved packing path) when it was
  /// released; false when it no longer parses.
  bool load_scene_locked();
  /// What status.json holds (caller holds mutex).
  nlohmann::json status_locked() const;
  /// The API view; full adds the scene and the summary (caller must not hold mutex).
  nlohmann::json to_json(bool full) const;
  JobState current_state() const;
  /// The scene's `name`, or null: what a job list shows without the whole scene.
  nlohmann::json scene_name() const;
};

}  // namespace shearcell::server

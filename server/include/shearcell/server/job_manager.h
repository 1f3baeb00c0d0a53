// The job registry and its state machine: validates and creates jobs, keeps them durable
// in the JobStore, hands specs to the Executor and turns what runs report into status
// changes and events. The HTTP routes (job_routes.cpp) parse requests and call it; it
// answers jobs or domain errors (service_error.h), never HTTP, and never runs a simulation.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "shearcell/json/scene_codec.h"
#include "shearcell/server/executor.h"
#include "shearcell/server/job.h"
#include "shearcell/server/job_store.h"
#include "shearcell/server/metrics.h"
#include "shearcell/server/server_config.h"
#include "shearcell/server/service_error.h"

namespace shearcell::server {

/// A scene checked and ready to become a job.
// clang-tidy 14 reports the implicit members of any struct holding nlohmann::json as
// throwing (json's destructor may allocate); nothing here throws.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct PreparedScene {
  nlohmann::json doc;
  Scene scene;
  std::string packing_path;
};

/// POST /v1/jobs, parsed: the scene (bare, or the `scene` member of {scene, tags}).
// NOLINTNEXTLINE(bugprone-exception-escape): as PreparedScene
struct JobRequest {
  nlohmann::json scene;
  std::string scene_pointer;  ///< where the scene is in the body: "" or "/scene"
  std::map<std::string, std::string> tags;
  std::string idempotency_key;
  std::string body_hash;  ///< identifies the body for the idempotency key
};

struct Submission {
  std::shared_ptr<Job> job;
  bool replayed = false;  ///< the idempotency key's earlier job, not a new one
};

struct Cancellation {
  std::shared_ptr<Job> job;
  bool already_cancelled = false;
};

struct JobListQuery {
  std::optional<JobState> state;
  std::vector<std::pair<std::string, std::string>> tags;
  std::size_t limit = 50;
  std::string page_token;
};

struct JobPage {
  std::vector<std::shared_ptr<Job>> jobs;  ///< newest first
  std::optional<std::string> next_page_token;
};

class JobManager : public JobListener {
 public:
  JobManager(const ServerConfig& config, JobStore& store, Metrics& metrics);
  ~JobManager() override;

  /// The executor is created by the manager's owner and must outlive the manager's use.
  void set_executor(Executor* executor) { executor_ = executor; }
  /// Loads the store and queues/resumes what was unfinished (service.md "Durability").
  /// stored_sweeps: the sweeps on disk; a job of any other sweep belongs to a sweep whose
  /// creation was interrupted (never acknowledged) and is dropped.
  void recover(const std::set<std::string>& stored_sweeps);
  void set_draining() { draining_.store(true); }
  /// Read-only degraded mode (the store could not be written at start): jobs are listed
  /// and served, nothing is created, changed or run. recover() then writes nothing.
  void set_read_only(const std::string& reason);
  bool read_only() const;
  /// Why the store cannot take new work now (read-only mode, or a disk with less than a
  /// mebibyte free), or nothing.
  std::optional<ServiceError> storage_error_now() const;
  /// shutting_down while draining, else storage_error_now().
  std::optional<ServiceError> intake_error_now() const;
  bool draining() const { return draining_.load(); }

  Result<Submission> submit(JobRequest request);
  /// Checks a scene document; errors carry pointers prefixed with `pointer_prefix`.
  std::optional<ServiceError> prepare(const nlohmann::json& scene_doc,
                                      const std::string& pointer_prefix, PreparedScene& out) const;
  /// Creates a job from a prepared scene (sweeps call this); throws StoreError on store
  /// failure, leaving nothing behind. enqueue_now = false: stored and listed but not
  /// queued until enqueue() (a sweep queues its jobs once its document is stored).
  std::shared_ptr<Job> create(PreparedScene prepared, std::map<std::string, std::string> tags,
                              const std::string& sweep_id, const std::string& idempotency_key,
                              const std::string& body_hash, bool enqueue_now = true);
  void enqueue(const std::shared_ptr<Job>& job);
  /// Forgets and deletes a job that was created but never queued.
  void discard(const std::string& id);
  /// Queue slots left (submissions beyond them are refused with queue_full).
  std::size_t free_slots() const;
  ServiceError queue_full_error() const;

  std::shared_ptr<Job> find(const std::string& id) const;
  /// The job, or job_not_found saying whether the id is malformed or unknown.
  Result<std::shared_ptr<Job>> lookup(const std::string& id) const;
  JobPage list(const JobListQuery& q) const;
  Result<Cancellation> cancel(const std::string& id);
  /// A failed or cancelled job continues from its last checkpoint (job_resume.cpp).
  Result<std::shared_ptr<Job>> resume(const std::string& id);
  /// A sweep's jobs are created between these: the executor may run them as one unit.
  void begin_batch() { executor_->begin_batch(); }
  void end_batch() { executor_->end_batch(); }
  std::optional<ServiceError> remove(const std::string& id);
  std::map<std::string, std::int64_t> count_by_state() const;
  /// Deletes finished jobs older than --retain-days.
  void expire_old_jobs();

  // JobListener (executor threads)
  std::optional<Failure> admit(const std::string& id) override;
  void on_started(const std::string& id, std::shared_ptr<analysis::RunAnalysis> analysis) override;
  void on_progress(const std::string& id, const nlohmann::json& progress) override;
  void on_observables(const std::string& id, const nlohmann::json& record) override;
  void on_log(const std::string& id, const std::string& line) override;
  void on_finished(const std::string& id, const RunOutcome& outcome) override;

  static ServiceError job_not_found(const std::string& id);

 private:
  /// The estimated work of a validated scene against --max-scene-steps and
  /// --max-output-bytes (limit_exceeded naming the limit and the stage).
  std::optional<ServiceError> work_limit_error(const Scene& scene, const std::string& prefix) const;
  JobSpec spec_for(const Job& job) const;
  /// After a restart: true when the executor follows the job where it still runs.
  bool reattach(Job& job);
  void transition_locked(Job& job, JobState to, nlohmann::json extra = {});
  /// Every event goes through here, so shearcell_events_total counts them all.
  void append_event(Job& job, const std::string& type, nlohmann::json data, bool sync = false);
  void append_log(Job& job, const std::string& line);

  const ServerConfig& config_;
  JobStore& store_;
  Metrics& metrics_;
  Executor* executor_ = nullptr;
  std::atomic<bool> draining_{false};
  std::string read_only_reason_;  ///< set once, before the HTTP server starts
  mutable std::mutex mutex_;      ///< guards jobs_ and idempotency_
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::map<std::string, std::string> idempotency_;  ///< key -> job id
  std::mutex submit_mutex_;  ///< one submission at a time: capacity and keys stay exact
};

}  // namespace shearcell::server

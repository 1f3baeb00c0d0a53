// The job registry and its state machine: validates and creates jobs, keeps them durable
// in the JobStore, hands specs to the Executor and turns what runs report into status
// changes and events. HTTP handlers call it; it never runs a simulation itself.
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
#include "shearcell/server/api_result.h"
#include "shearcell/server/executor.h"
#include "shearcell/server/job.h"
#include "shearcell/server/job_store.h"
#include "shearcell/server/metrics.h"
#include "shearcell/server/server_config.h"

namespace shearcell::server {

/// A scene checked and ready to become a job.
struct PreparedScene {
  nlohmann::json doc;
  Scene scene;
  std::string packing_path;
};

struct JobListQuery {
  std::optional<JobState> state;
  std::vector<std::pair<std::string, std::string>> tags;
  std::size_t limit = 50;
  std::string page_token;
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
  std::optional<Problem> storage_problem_now() const;
  bool draining() const { return draining_.load(); }

  /// POST /v1/jobs with the parsed body.
  ApiResult submit(const nlohmann::json& body, const std::string& idempotency_key);
  /// Checks a scene document; errors carry pointers prefixed with `pointer_prefix`.
  std::optional<Problem> prepare(const nlohmann::json& scene_doc, const std::string& pointer_prefix,
                                 PreparedScene& out) const;
  /// Creates a job from a prepared scene (sweeps call this); throws StoreError on store
  /// failure, leaving nothing behind. enqueue_now = false: stored and listed but not
  /// queued until enqueue() (a sweep queues its jobs once its document is stored).
  std::shared_ptr<Job> create(PreparedScene prepared, std::map<std::string, std::string> tags,
                              const std::string& sweep_id, const std::string& idempotency_key,
                              const std::string& body_hash, bool enqueue_now = true);
  void enqueue(const std::shared_ptr<Job>& job);
  /// Forgets and deletes a job that was created but never queued.
  void discard(const std::string& id);
  /// Queue slots left (submissions beyond them get 503).
  std::size_t free_slots() const;
  Problem queue_full_problem() const;

  std::shared_ptr<Job> find(const std::string& id) const;
  ApiResult get(const std::string& id) const;
  ApiResult list(const JobListQuery& q) const;
  ApiResult cancel(const std::string& id);
  /// POST /v1/jobs/{id}/resume: a failed or cancelled job continues from its last
  /// checkpoint (job_resume.cpp).
  ApiResult resume(const std::string& id);
  /// A sweep's jobs are created between these: the executor may run them as one unit.
  void begin_batch() { executor_->begin_batch(); }
  void end_batch() { executor_->end_batch(); }
  ApiResult remove(const std::string& id);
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

  static Problem not_found(const std::string& id);
  /// Checks a request's `tags` (at most 32; names 1-64 of [A-Za-z0-9_.-], so that
  /// `?tag=KEY:VALUE` can name them; string values up to 256 characters) into `out`;
  /// errors point at /tags/...
  static void parse_tags(const nlohmann::json& tags, std::map<std::string, std::string>& out,
                         std::vector<ProblemFieldError>& errors);

 private:
  /// The estimated work of a validated scene against --max-scene-steps and
  /// --max-output-bytes (422 limit-exceeded naming the limit and the stage).
  std::optional<Problem> work_limit_problem(const Scene& scene, const std::string& prefix) const;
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

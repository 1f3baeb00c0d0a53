#include "shearcell/server/job_manager.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>

#include "shearcell/server/daemon_log.h"
#include "shearcell/server/failure_kind.h"
#include "shearcell/server/id_generator.h"
#include "shearcell/server/job_runner.h"
#include "shearcell/work_estimate.h"

namespace shearcell::server {
namespace {

double now_unix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

JobManager::JobManager(const ServerConfig& config, JobStore& store, Metrics& metrics)
    : config_(config), store_(store), metrics_(metrics) {}

JobManager::~JobManager() = default;

void JobManager::set_read_only(const std::string& reason) {
  read_only_reason_ = reason;
}

bool JobManager::read_only() const {
  return !read_only_reason_.empty();
}

std::optional<ServiceError> JobManager::storage_error_now() const {
  if (read_only())
    return ServiceError::make(ErrorKind::read_only,
                              "the service started read-only because " + read_only_reason_ +
                                  "; jobs can be listed and downloaded. Free space or fix the "
                                  "data directory, then restart the daemon");
  constexpr std::uint64_t kMinFreeBytes = 1u << 20;
  const std::uint64_t free = store_.free_bytes();
  if (free >= kMinFreeBytes) return std::nullopt;
  return store_error(ENOSPC, "the data directory " + store_.data_dir() + " has " +
                                 std::to_string(free) + " bytes free");
}

std::optional<ServiceError> JobManager::intake_error_now() const {
  if (draining())
    return ServiceError::make(ErrorKind::shutting_down, "the service is shutting down");
  return storage_error_now();
}

ServiceError JobManager::job_not_found(const std::string& id) {
  return ServiceError::not_found(ErrorKind::job_not_found, 'j', "job", id);
}

std::size_t JobManager::free_slots() const {
  if (!executor_) return 0;
  const std::size_t cap = executor_->capacity();
  const std::size_t used = executor_->queued();
  return used >= cap ? 0 : cap - used;
}

ServiceError JobManager::queue_full_error() const {
  ServiceError e = ServiceError::make(
      ErrorKind::queue_full,
      "the queue holds its limit of " + std::to_string(config_.max_queue) + " jobs; retry later");
  e.limit = std::make_pair(std::string("max_queue"), nlohmann::json(config_.max_queue));
  return e;
}

std::optional<ServiceError> JobManager::prepare(const nlohmann::json& doc,
                                                const std::string& prefix,
                                                PreparedScene& out) const {
  auto invalid = [&](std::vector<FieldError> errors) {
    ServiceError e = ServiceError::make(ErrorKind::invalid_scene,
                                        std::to_string(errors.size()) + " problem(s) in the scene");
    e.errors = std::move(errors);
    return e;
  };
  if (!doc.is_object()) return invalid({{prefix, "must be a JSON object (a scene)"}});
  if (doc.contains("particles") && doc["particles"].is_object() &&
      doc["particles"].contains("from_file")) {
    return invalid({{prefix + "/particles/from_file",
                     "not accepted by the service (it names a server file); use from_job"}});
  }
  json::SceneLimits limits;
  limits.max_particles = config_.max_particles;
  limits.max_steps = config_.max_steps;
  json::ParsedScene parsed = json::parse_scene(doc, limits);
  if (!parsed.errors.empty() || !parsed.scene) {
    // Limits first, with their names: they are configuration, not scene mistakes.
    for (const auto& e : parsed.errors) {
      if (e.kind == SceneErrorKind::particle_limit)
        return ServiceError::limit_error(
            "max_particles", config_.max_particles, prefix + e.pointer,
            "at most " + std::to_string(config_.max_particles) + " particles (--max-particles)");
      if (e.kind == SceneErrorKind::step_limit)
        return ServiceError::limit_error(
            "max_steps", config_.max_steps, prefix + e.pointer,
            "at most " + std::to_string(config_.max_steps) + " steps per stage (--max-steps)");
    }
    std::vector<FieldError> errors;
    for (const auto& e : parsed.errors) errors.push_back({prefix + e.pointer, e.detail});
    if (errors.empty()) errors.push_back({prefix, "the scene could not be read"});
    return invalid(std::move(errors));
  }
  if (auto error = work_limit_error(*parsed.scene, prefix)) return error;
  out.doc = doc;
  out.scene = std::move(*parsed.scene);
  out.packing_path.clear();
  if (parsed.from_job) {
    const std::string& src = *parsed.from_job;
    const std::string ptr = prefix + "/particles/from_job";
    auto job = IdGenerator::valid(src, 'j') ? find(src) : nullptr;
    if (!job) return invalid({{ptr, "no job '" + src.substr(0, 64) + "'"}});
    if (job->current_state() != JobState::succeeded)
      return invalid({{ptr, "job " + src + " has not succeeded (state " +
                                to_string(job->current_state()) + ")"}});
    const std::string ckpt = store_.job_file(src, "checkpoint.h5");
    std::error_code ec;
    if (!std::filesystem::exists(ckpt, ec))
      return invalid({{ptr, "job " + src + " has no final checkpoint"}});
    // With a frame, the packing is that frame of the job's trajectory (fresh springs).
    out.packing_path = out.scene.particles.frame ? store_.job_file(src, "trajectory.h5") : ckpt;
  }
  return std::nullopt;
}

std::optional<ServiceError> JobManager::work_limit_error(const Scene& scene,
                                                         const std::string& prefix) const {
  const WorkEstimate work = estimate_work(scene);
  auto sci = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return std::string(buf);
  };
  if (work.steps > config_.max_scene_steps) {
    return ServiceError::limit_error(
        "max_scene_steps", config_.max_scene_steps,
        prefix + "/protocol/" + std::to_string(work.busiest_stage),
        "the scene needs an estimated " + sci(work.steps) + " steps (stage " +
            std::to_string(work.busiest_stage) + ": " + work.busiest_stage_reason +
            "), beyond the service's limit of " + sci(config_.max_scene_steps) +
            " (--max-scene-steps); shorten the protocol or run it with the shearcell CLI");
  }
  if (work.output_bytes > config_.max_output_bytes) {
    return ServiceError::limit_error(
        "max_output_bytes", config_.max_output_bytes, prefix + "/output",
        "the scene would write an estimated " + sci(work.output_bytes) + " bytes (" +
            sci(work.disc_count) + " discs; most in stage " +
            std::to_string(work.largest_output_stage) + "), beyond the service's limit of " +
            sci(config_.max_output_bytes) +
            " bytes (--max-output-bytes); write frames and observables less often");
  }
  return std::nullopt;
}

Result<Submission> JobManager::submit(JobRequest request) {
  const std::string& key = request.idempotency_key;
  // Parsing and validating (a listed packing can be large) reads no state the lock
  // guards, so it runs before it and one big scene does not hold every other submission;
  // its error is answered after the key check, in the order a retry expects.
  PreparedScene prepared;
  std::optional<ServiceError> invalid = prepare(request.scene, request.scene_pointer, prepared);
  std::lock_guard submit_lock(submit_mutex_);
  if (!key.empty()) {
    std::shared_ptr<Job> previous;
    {
      std::lock_guard lock(mutex_);
      if (auto it = idempotency_.find(key); it != idempotency_.end()) {
        if (auto jt = jobs_.find(it->second); jt != jobs_.end()) previous = jt->second;
      }
    }
    if (previous) {
      if (previous->body_hash == request.body_hash) return Submission{previous, true};
      return ServiceError::make(
          ErrorKind::idempotency_key_reused,
          "Idempotency-Key '" + key + "' was used for job " + previous->id + " with another body");
    }
  }
  if (auto error = intake_error_now()) return *error;
  if (invalid) return *invalid;
  if (free_slots() == 0) return queue_full_error();
  std::shared_ptr<Job> job;
  try {
    job = create(std::move(prepared), std::move(request.tags), "", key, request.body_hash);
  } catch (const StoreError& e) {
    return store_error(e.os_error(), e.what());
  }
  if (!job) return queue_full_error();
  return Submission{job, false};
}

JobSpec JobManager::spec_for(const Job& job) const {
  JobSpec spec;
  spec.id = job.id;
  spec.scene = job.scene;
  spec.scene_json = job.scene_doc.dump();
  spec.job_dir = job.dir;
  spec.packing_path = job.packing_path;
  spec.max_seconds = config_.max_job_seconds;
  spec.max_disk = config_.max_disk;
  spec.store_dir = store_.data_dir();
  return spec;
}

std::shared_ptr<Job> JobManager::create(PreparedScene prepared,
                                        std::map<std::string, std::string> tags,
                                        const std::string& sweep_id, const std::string& key,
                                        const std::string& body_hash, bool enqueue_now) {
  const std::string id = IdGenerator::next('j');
  auto job = std::make_shared<Job>(id, store_.job_dir(id));
  job->scene_doc = std::move(prepared.doc);
  job->scene = std::move(prepared.scene);
  job->packing_path = prepared.packing_path;
  job->tags = std::move(tags);
  job->sweep_id = sweep_id;
  job->idempotency_key = key;
  job->body_hash = body_hash;
  job->created_at = rfc3339_now();
  job->created_unix = now_unix();
  store_.create(*job);
  try {
    // The first event is the creation's commit mark: recover() drops a queued job
    // without it (a crash came between the folder and this line; nobody was answered).
    append_event(*job, "state", {{"state", "queued"}}, true);
  } catch (...) {
    store_.remove(id);
    throw;
  }
  append_log(*job, "queued");
  {
    std::lock_guard lock(mutex_);
    jobs_[id] = job;
    if (!key.empty()) idempotency_[key] = id;
  }
  if (!enqueue_now) return job;
  if (executor_->submit(spec_for(*job), false) != SubmitResult::accepted) {
    std::lock_guard lock(mutex_);
    jobs_.erase(id);
    if (!key.empty()) idempotency_.erase(key);
    job->events.close();
    job->log_file.close();
    store_.remove(id);
    return nullptr;
  }
  metrics_.count_submitted();
  DaemonLog::write(LogLevel::info, "job_submitted", {{"job", id}, {"sweep", sweep_id}});
  return job;
}

void JobManager::enqueue(const std::shared_ptr<Job>& job) {
  executor_->submit(spec_for(*job), true);
  metrics_.count_submitted();
  DaemonLog::write(LogLevel::info, "job_submitted", {{"job", job->id}, {"sweep", job->sweep_id}});
}

void JobManager::discard(const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    jobs_.erase(id);
  }
  store_.remove(id);
}

std::shared_ptr<Job> JobManager::find(const std::string& id) const {
  if (!IdGenerator::valid(id, 'j')) return nullptr;
  std::lock_guard lock(mutex_);
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second;
}

Result<std::shared_ptr<Job>> JobManager::lookup(const std::string& id) const {
  auto job = find(id);
  if (!job) return job_not_found(id);
  return job;
}

JobPage JobManager::list(const JobListQuery& q) const {
  std::vector<std::shared_ptr<Job>> all;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, job] : jobs_) all.push_back(job);
  }
  std::reverse(all.begin(), all.end());  // ids grow with time: newest first
  JobPage page;
  for (const auto& job : all) {
    if (!q.page_token.empty() && job->id >= q.page_token) continue;
    if (q.state && job->current_state() != *q.state) continue;
    bool match = true;
    for (const auto& [k, v] : q.tags) {
      auto it = job->tags.find(k);
      if (it == job->tags.end() || it->second != v) match = false;
    }
    if (!match) continue;
    if (page.jobs.size() >= q.limit) {
      page.next_page_token = page.jobs.back()->id;
      break;
    }
    page.jobs.push_back(job);
  }
  return page;
}

void JobManager::transition_locked(Job& job, JobState to, nlohmann::json extra) {
  job.state = to;
  if (to == JobState::running && job.started_unix == 0) {
    job.started_at = rfc3339_now();
    job.started_unix = now_unix();
  }
  if (is_terminal(to)) {
    job.finished_at = rfc3339_now();
    job.finished_unix = now_unix();
    job.interrupted = false;
  }
  store_.save_status(job);
  nlohmann::json data = {{"state", to_string(to)}};
  if (extra.is_object())
    for (auto& [k, v] : extra.items()) data[k] = v;
  try {
    append_event(job, "state", std::move(data), true);
    if (is_terminal(to)) append_event(job, "end", {{"state", to_string(to)}}, true);
  } catch (const StoreError& e) {
    // status.json holds the state; recover() adds a missing end event.
    DaemonLog::write(LogLevel::warn, "event_write_failed", {{"job", job.id}, {"what", e.what()}});
  }
  if (is_terminal(to)) {
    metrics_.count_finished(to_string(to));
    job.release_finished_locked();
  }
  append_log(job, std::string("state ") + to_string(to));
  DaemonLog::write(LogLevel::info, "job_state", {{"job", job.id}, {"state", to_string(to)}});
}

void JobManager::append_event(Job& job, const std::string& type, nlohmann::json data, bool sync) {
  job.events.append(type, std::move(data), sync);
  metrics_.count_events();
}

void JobManager::append_log(Job& job, const std::string& line) {
  job.log_file.append(rfc3339_now() + " " + line + "\n");
}

Result<Cancellation> JobManager::cancel(const std::string& id) {
  auto job = find(id);
  if (!job) return job_not_found(id);
  if (read_only()) return *storage_error_now();
  bool already_cancelled = false;
  {
    std::lock_guard lock(job->mutex);
    switch (job->state) {
      case JobState::cancelled:
        already_cancelled = true;
        break;
      case JobState::succeeded:
      case JobState::failed:
        return ServiceError::make(
            ErrorKind::job_finished,
            "job " + id + " already " + to_string(job->state) + "; nothing to cancel");
      case JobState::cancelling:
        break;
      case JobState::queued:
      case JobState::running: {
        const CancelResult r = executor_->cancel(id);
        transition_locked(*job, JobState::cancelling);
        if (r == CancelResult::removed_from_queue) transition_locked(*job, JobState::cancelled);
        break;
      }
    }
  }
  return Cancellation{job, already_cancelled};
}

std::optional<ServiceError> JobManager::remove(const std::string& id) {
  auto job = find(id);
  if (!job) return job_not_found(id);
  if (read_only()) return storage_error_now();
  {
    std::lock_guard lock(job->mutex);
    if (!is_terminal(job->state))
      return ServiceError::make(ErrorKind::job_running,
                                "job " + id + " is " + to_string(job->state) +
                                    "; cancel it and wait for cancelled first");
  }
  {
    std::lock_guard lock(mutex_);
    jobs_.erase(id);
    if (!job->idempotency_key.empty()) idempotency_.erase(job->idempotency_key);
  }
  job->events.close();
  job->log_file.close();
  store_.remove(id);
  DaemonLog::write(LogLevel::info, "job_deleted", {{"job", id}});
  return std::nullopt;
}

std::map<std::string, std::int64_t> JobManager::count_by_state() const {
  std::map<std::string, std::int64_t> counts;
  for (JobState s : {JobState::queued, JobState::running, JobState::cancelling, JobState::succeeded,
                     JobState::failed, JobState::cancelled})
    counts[to_string(s)] = 0;
  std::vector<std::shared_ptr<Job>> all;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, job] : jobs_) all.push_back(job);
  }
  for (const auto& job : all) ++counts[to_string(job->current_state())];
  return counts;
}

void JobManager::expire_old_jobs() {
  if (config_.retain_days <= 0) return;
  const double cutoff = now_unix() - config_.retain_days * 86400.0;
  std::vector<std::shared_ptr<Job>> all;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, job] : jobs_) all.push_back(job);
  }
  // Job locks are taken without the registry lock held: recover() nests them the other way.
  std::vector<std::string> old;
  for (const auto& job : all) {
    std::lock_guard jl(job->mutex);
    if (is_terminal(job->state) && job->finished_unix > 0 && job->finished_unix < cutoff)
      old.push_back(job->id);
  }
  for (const auto& id : old) {
    if (auto error = remove(id))
      DaemonLog::write(LogLevel::warn, "expire_failed", {{"job", id}, {"what", error->detail}});
  }
}

void JobManager::recover(const std::set<std::string>& stored_sweeps) {
  auto loaded = store_.load_all(!read_only());
  if (read_only()) {
    // Serve what is there, exactly as it is on disk: no repair, no resume, no requeue.
    std::lock_guard reg(mutex_);
    for (auto& job : loaded) jobs_[job->id] = job;
    DaemonLog::write(LogLevel::warn, "store_loaded_read_only",
                     {{"jobs", loaded.size()}, {"reason", read_only_reason_}});
    return;
  }
  std::vector<std::shared_ptr<Job>> resume, requeue;
  std::size_t dropped = 0;
  for (auto& job : loaded) {
    // Creations a crash interrupted before anyone was answered: a queued job without its
    // first event, or a job of a sweep whose document was never written (it is written
    // once, after all its jobs). They never run.
    const bool half_created = job->state == JobState::queued && job->events.last_seq() == 0;
    const bool orphan = !job->sweep_id.empty() && !stored_sweeps.count(job->sweep_id);
    if (half_created || orphan) {
      DaemonLog::write(LogLevel::warn, "store_drop_unacknowledged",
                       {{"job", job->id},
                        {"sweep", job->sweep_id},
                        {"reason", orphan ? "its sweep's creation was interrupted"
                                          : "its creation was interrupted"}});
      store_.remove(job->id);
      ++dropped;
      continue;
    }
    std::lock_guard lock(job->mutex);
    if (!is_terminal(job->state)) {
      if (!job->load_scene_locked()) {
        job->error = {{"kind", to_string(FailureKind::interrupted)},
                      {"message", "the stored scene no longer parses after the restart"}};
        transition_locked(*job, JobState::failed, {{"error", job->error}});
      }
    }
    {
      std::lock_guard reg(mutex_);
      jobs_[job->id] = job;
      if (!job->idempotency_key.empty()) idempotency_[job->idempotency_key] = job->id;
    }
    switch (job->state) {
      case JobState::queued:
        requeue.push_back(job);
        break;
      case JobState::running:
        resume.push_back(job);
        break;
      case JobState::cancelling:
        transition_locked(*job, JobState::cancelled,
                          {{"reason", "daemon restarted while cancelling"}});
        break;
      default:
        if (!job->events.has_end())
          append_event(*job, "end", {{"state", to_string(job->state)}}, true);
        break;
    }
  }
  for (auto& resumed : resume) {
    Job* job = resumed.get();
    if (reattach(*job)) continue;  // still running on the cluster
    JobSpec spec = spec_for(*job);
    spec.resume = true;
    spec.logged_observables = job->events.count("observables");
    {
      std::lock_guard lock(job->mutex);
      ++job->resumes;
      job->interrupted = false;
      store_.save_status(*job);
      append_event(*job, "state",
                   {{"state", "running"},
                    {"resumed", true},
                    {"reason", "daemon restart: continuing from the last checkpoint"}},
                   true);
      append_log(*job, "daemon restarted: resuming");
    }
    metrics_.count_resumed();
    executor_->submit(std::move(spec), true);
    DaemonLog::write(LogLevel::info, "job_resumed", {{"job", job->id}});
  }
  for (auto& queued : requeue) {
    Job* job = queued.get();
    if (reattach(*job)) continue;  // still pending on the cluster
    executor_->submit(spec_for(*job), true);
    DaemonLog::write(LogLevel::info, "job_requeued", {{"job", job->id}});
  }
  DaemonLog::write(LogLevel::info, "store_loaded",
                   {{"jobs", loaded.size() - dropped},
                    {"resumed", resume.size()},
                    {"requeued", requeue.size()},
                    {"dropped_unacknowledged", dropped}});
}

// ---- JobListener -------------------------------------------------------------------------

std::optional<Failure> JobManager::admit(const std::string& id) {
  (void)id;
  if (config_.max_disk == 0) return std::nullopt;
  const std::uint64_t used = store_.disk_usage();
  if (used < config_.max_disk) return std::nullopt;
  return make_failure(FailureKind::resource_limit,
                      "the job store holds " + std::to_string(used) +
                          " bytes, at or above --max-disk " + std::to_string(config_.max_disk),
                      "delete finished jobs (DELETE /v1/jobs/{id}) or raise --max-disk");
}

void JobManager::on_started(const std::string& id,
                            std::shared_ptr<analysis::RunAnalysis> analysis) {
  auto job = find(id);
  if (!job) return;
  std::lock_guard lock(job->mutex);
  job->analysis = std::move(analysis);
  if (job->state == JobState::queued) transition_locked(*job, JobState::running);
}

void JobManager::on_progress(const std::string& id, const nlohmann::json& progress) {
  auto job = find(id);
  if (!job) return;
  std::lock_guard lock(job->mutex);
  const std::int64_t before =
      job->progress.is_object() ? job->progress.value("step", std::int64_t{0}) : 0;
  const std::int64_t after = progress.value("step", std::int64_t{0});
  if (after > before) metrics_.add_steps(after - before);
  job->progress = progress;
  const auto now = std::chrono::steady_clock::now();
  if (now - job->last_progress_event >= std::chrono::seconds(1)) {
    job->last_progress_event = now;
    append_event(*job, "progress", progress);
  }
}

void JobManager::on_observables(const std::string& id, const nlohmann::json& record) {
  auto job = find(id);
  if (!job) return;
  append_event(*job, "observables", record);
  metrics_.count_observables();
}

void JobManager::on_log(const std::string& id, const std::string& line) {
  auto job = find(id);
  if (!job) return;
  append_log(*job, line);
  append_event(*job, "log", {{"message", line}});
}

void JobManager::on_finished(const std::string& id, const RunOutcome& outcome) {
  auto job = find(id);
  if (!job) return;
  std::lock_guard lock(job->mutex);
  if (outcome.kind == RunOutcome::Kind::interrupted) {
    // Not the user's cancel: the job stays running on disk and resumes on the next start.
    job->interrupted = true;
    if (job->state == JobState::cancelling) {
      store_.save_status(*job);
      return;
    }
    store_.save_status(*job);
    append_log(*job, "interrupted by shutdown at step " + std::to_string(outcome.cursor.step) +
                         "; resumes on the next start");
    append_event(*job, "log",
                 {{"message", "interrupted by daemon shutdown; resumes on the next start"},
                  {"step", outcome.cursor.step}},
                 true);
    return;
  }
  if (job->progress.is_object() && outcome.kind == RunOutcome::Kind::succeeded) {
    job->progress["fraction"] = 1.0;
    job->progress["eta_s"] = 0.0;
  }
  job->summary = outcome.summary;
  job->analysis.reset();
  switch (outcome.kind) {
    case RunOutcome::Kind::succeeded:
      transition_locked(*job, JobState::succeeded);
      break;
    case RunOutcome::Kind::failed: {
      Failure f = outcome.failure.value_or(make_failure(FailureKind::internal, "the run failed"));
      job->error = json::to_json(f);
      append_log(*job, "failed: " + f.kind + ": " + f.message);
      transition_locked(*job, JobState::failed, {{"error", job->error}});
      break;
    }
    case RunOutcome::Kind::cancelled:
    case RunOutcome::Kind::interrupted:
      // A reason when someone else cancelled it (scancel on the cluster).
      transition_locked(*job, JobState::cancelled,
                        outcome.failure ? nlohmann::json{{"reason", outcome.failure->message}}
                                        : nlohmann::json{});
      break;
  }
}

}  // namespace shearcell::server

// The JobManager's continuation paths, apart from its core state machine: re-attaching
// after a restart to a job that still runs outside the daemon (Slurm), and
// POST /v1/jobs/{id}/resume, which puts a failed or cancelled job back in the queue to
// continue from its last checkpoint (JobRunner's resume, bit-identical to a run that was
// never stopped; without a checkpoint it restarts from the beginning, also identically).
#include <filesystem>

#include "shearcell/server/daemon_log.h"
#include "shearcell/server/job_manager.h"

namespace shearcell::server {

bool JobManager::reattach(Job& job) {
  JobSpec spec = spec_for(job);
  spec.logged_observables = job.events.count("observables");
  if (!executor_->reattach(spec)) return false;
  std::lock_guard lock(job.mutex);
  append_log(job, "daemon restarted: following the job where it runs");
  DaemonLog::write(LogLevel::info, "job_reattached", {{"job", job.id}});
  return true;
}

ApiResult JobManager::resume(const std::string& id) {
  auto job = find(id);
  if (!job) return ApiResult::fail(not_found(id));
  if (draining()) {
    Problem p = Problem::make(503, "shutting-down", "the service is shutting down");
    p.retry_after_s = 5;
    return ApiResult::fail(p);
  }
  {
    std::lock_guard lock(job->mutex);
    const JobState previous = job->state;
    if (previous == JobState::succeeded)
      return ApiResult::fail(
          Problem::make(409, "job-not-resumable",
                        "job " + id +
                            " succeeded; nothing to resume (start a new job from its final state "
                            "with particles.from_job)"));
    if (!is_terminal(previous))
      return ApiResult::fail(
          Problem::make(409, "job-not-resumable",
                        "job " + id + " is " + to_string(previous) +
                            "; only failed or cancelled jobs resume (cancel it first)"));
    // A finished job released its scene (Job::release_finished_locked): read it again.
    if (!job->load_scene_locked())
      return ApiResult::fail(Problem::make(
          409, "job-not-resumable", "job " + id + ": its stored scene.json no longer parses"));
    JobSpec spec = spec_for(*job);
    spec.resume = true;
    spec.logged_observables = job->events.count("observables");
    std::error_code ec;
    const bool from_checkpoint =
        std::filesystem::exists(std::filesystem::path(job->dir) / "checkpoint.h5", ec);
    if (executor_->submit(std::move(spec), false) != SubmitResult::accepted)
      return ApiResult::fail(queue_full_problem());
    nlohmann::json previous_error = job->error;
    job->error = nullptr;
    job->summary = nullptr;
    job->finished_at.clear();
    job->finished_unix = 0;
    ++job->resumes;
    nlohmann::json extra = {{"resumed", true},
                            {"previous_state", to_string(previous)},
                            {"from_checkpoint", from_checkpoint}};
    if (!previous_error.is_null()) extra["previous_error"] = previous_error;
    transition_locked(*job, JobState::queued, std::move(extra));
    append_log(*job, from_checkpoint
                         ? "resume requested: continuing from the last checkpoint"
                         : "resume requested: no checkpoint, restarting from the start");
  }
  metrics_.count_resumed();
  DaemonLog::write(LogLevel::info, "job_resume_requested", {{"job", id}});
  ApiResult r = ApiResult::ok(202, job->to_json(false));
  r.headers["Location"] = "/v1/jobs/" + id;
  return r;
}

}  // namespace shearcell::server

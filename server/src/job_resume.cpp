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

Result<std::shared_ptr<Job>> JobManager::resume(const std::string& id) {
  auto job = find(id);
  if (!job) return job_not_found(id);
  if (draining())
    return ServiceError::make(ErrorKind::shutting_down, "the service is shutting down");
  {
    std::lock_guard lock(job->mutex);
    const JobState previous = job->state;
    if (previous == JobState::succeeded)
      return ServiceError::make(
          ErrorKind::job_not_resumable,
          "job " + id +
              " succeeded; nothing to resume (start a new job from its final state with "
              "particles.from_job)");
    if (!is_terminal(previous))
      return ServiceError::make(ErrorKind::job_not_resumable,
                                "job " + id + " is " + to_string(previous) +
                                    "; only failed or cancelled jobs resume (cancel it first)");
    // A finished job released its scene (Job::release_finished_locked): read it again.
    if (!job->load_scene_locked())
      return ServiceError::make(ErrorKind::job_not_resumable,
                                "job " + id + ": its stored scene.json no longer parses");
    JobSpec spec = spec_for(*job);
    spec.resume = true;
    spec.logged_observables = job->events.count("observables");
    std::error_code ec;
    const bool from_checkpoint =
        std::filesystem::exists(std::filesystem::path(job->dir) / "checkpoint.h5", ec);
    if (executor_->submit(std::move(spec), false) != SubmitResult::accepted)
      return queue_full_error();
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
  return job;
}

}  // namespace shearcell::server

#include "shearcell/server/local_executor.h"

#include "shearcell/server/daemon_log.h"
#include "shearcell/server/job_runner.h"
#include "shearcell/server/worker_priority.h"

namespace shearcell::server {

LocalExecutor::LocalExecutor(int workers, int threads_per_job, int worker_nice,
                             std::size_t max_queue, JobListener& listener)
    : workers_(workers),
      threads_per_job_(threads_per_job),
      worker_nice_(worker_nice),
      listener_(listener),
      queue_(max_queue) {}

LocalExecutor::~LocalExecutor() {
  shutdown();
}

void LocalExecutor::start() {
  for (int i = 0; i < workers_; ++i) threads_.emplace_back([this] { work(); });
}

SubmitResult LocalExecutor::submit(JobSpec spec, bool force) {
  if (interrupting_.load()) return SubmitResult::shutting_down;
  return queue_.push(std::move(spec), force) ? SubmitResult::accepted : SubmitResult::queue_full;
}

CancelResult LocalExecutor::cancel(const std::string& id) {
  std::lock_guard lock(mutex_);
  if (queue_.remove(id)) return CancelResult::removed_from_queue;
  if (auto it = running_.find(id); it != running_.end()) {
    it->second->request();
    return CancelResult::signalled;
  }
  // It may sit between the queue and the running table: the worker checks this set.
  cancel_pending_.insert(id);
  return CancelResult::signalled;
}

ExecutionState LocalExecutor::poll(const std::string& id) const {
  {
    std::lock_guard lock(mutex_);
    if (running_.count(id)) return ExecutionState::running;
  }
  return queue_.contains(id) ? ExecutionState::queued : ExecutionState::unknown;
}

std::size_t LocalExecutor::running() const {
  std::lock_guard lock(mutex_);
  return running_.size();
}

void LocalExecutor::work() {
  deprioritize_this_thread(worker_nice_, "sc-worker");
  while (auto spec = queue_.pop()) {
    auto token = std::make_shared<CancelToken>();
    {
      std::lock_guard lock(mutex_);
      running_[spec->id] = token;
      if (cancel_pending_.erase(spec->id)) token->request();
    }
    RunOutcome outcome;
    if (auto refusal = listener_.admit(spec->id)) {
      outcome.kind = RunOutcome::Kind::failed;
      outcome.failure = refusal;
    } else if (token->requested()) {
      outcome.kind =
          interrupting_.load() ? RunOutcome::Kind::interrupted : RunOutcome::Kind::cancelled;
    } else {
      outcome = JobRunner::run(*spec, listener_, *token, interrupting_, threads_per_job_);
    }
    {
      std::lock_guard lock(mutex_);
      running_.erase(spec->id);
      cancel_pending_.erase(spec->id);
    }
    try {
      listener_.on_finished(spec->id, outcome);
    } catch (const std::exception& e) {
      DaemonLog::write(LogLevel::error, "job_finish_failed",
                       {{"job", spec->id}, {"what", e.what()}});
    }
  }
}

void LocalExecutor::shutdown() {
  if (threads_.empty()) return;
  interrupting_.store(true);
  queue_.close();
  {
    std::lock_guard lock(mutex_);
    for (auto& [id, token] : running_) token->request();
  }
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

}  // namespace shearcell::server

// The default executor: a fixed pool of worker threads in this process, each running one
// simulation at a time with --threads-per-job engine threads, --worker-nice levels below the
// HTTP threads.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "shearcell/server/executor.h"
#include "shearcell/server/job_queue.h"

namespace shearcell::server {

class LocalExecutor : public Executor {
 public:
  LocalExecutor(int workers, int threads_per_job, int worker_nice, std::size_t max_queue,
                JobListener& listener);
  ~LocalExecutor() override;

  void start() override;
  SubmitResult submit(JobSpec spec, bool force) override;
  CancelResult cancel(const std::string& id) override;
  ExecutionState poll(const std::string& id) const override;
  std::size_t queued() const override { return queue_.size(); }
  std::size_t running() const override;
  std::size_t capacity() const override { return queue_.capacity(); }
  int workers() const override { return workers_; }
  void shutdown() override;

 private:
  void work();

  const int workers_;
  const int threads_per_job_;
  const int worker_nice_;  ///< nice increment of the worker threads
  JobListener& listener_;
  JobQueue queue_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<CancelToken>> running_;
  std::set<std::string> cancel_pending_;  ///< popped but not yet registered as running
  std::vector<std::thread> threads_;
  std::atomic<bool> interrupting_{false};
};

}  // namespace shearcell::server

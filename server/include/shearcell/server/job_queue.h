// FIFO of job specs waiting for a worker, bounded by --max-queue.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

#include "shearcell/server/job_spec.h"

namespace shearcell::server {

class JobQueue {
 public:
  explicit JobQueue(std::size_t capacity) : capacity_(capacity) {}
  /// false when full (unless force) or closed.
  bool push(JobSpec spec, bool force);
  /// Blocks until a spec is available; nullopt once closed.
  std::optional<JobSpec> pop();
  bool remove(const std::string& id);
  bool contains(const std::string& id) const;
  std::size_t size() const;
  std::size_t capacity() const { return capacity_; }
  void close();

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable available_;
  std::deque<JobSpec> items_;
  bool closed_ = false;
};

}  // namespace shearcell::server

#include "shearcell/server/job_queue.h"

#include <algorithm>

namespace shearcell::server {

bool JobQueue::push(JobSpec spec, bool force) {
  {
    std::lock_guard lock(mutex_);
    if (closed_ || (!force && items_.size() >= capacity_)) return false;
    items_.push_back(std::move(spec));
  }
  available_.notify_one();
  return true;
}

std::optional<JobSpec> JobQueue::pop() {
  std::unique_lock lock(mutex_);
  available_.wait(lock, [&] { return closed_ || !items_.empty(); });
  if (closed_) return std::nullopt;
  JobSpec spec = std::move(items_.front());
  items_.pop_front();
  return spec;
}

bool JobQueue::remove(const std::string& id) {
  std::lock_guard lock(mutex_);
  auto it =
      std::find_if(items_.begin(), items_.end(), [&](const JobSpec& s) { return s.id == id; });
  if (it == items_.end()) return false;
  items_.erase(it);
  return true;
}

bool JobQueue::contains(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return std::any_of(items_.begin(), items_.end(), [&](const JobSpec& s) { return s.id == id; });
}

std::size_t JobQueue::size() const {
  std::lock_guard lock(mutex_);
  return items_.size();
}

void JobQueue::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  available_.notify_all();
}

}  // namespace shearcell::server

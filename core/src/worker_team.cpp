#include "worker_team.h"

#include <algorithm>

namespace shearcell {

namespace {

/// Waits until `ready()`; spins first (a step takes microseconds), then yields.
template <class Ready>
void wait_until(Ready ready) {
  for (int spin = 0; !ready(); ++spin)
    if (spin > 2000) std::this_thread::yield();
}

}  // namespace

int auto_thread_count(std::size_t discs, double crossing_share) {
  if (crossing_share > kMaxCrossingShare) return 1;
  const auto hardware = static_cast<std::size_t>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::clamp<std::size_t>(discs / kDiscsPerThread, 1, hardware));
}

WorkerTeam::WorkerTeam(int threads) {
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
}

WorkerTeam::~WorkerTeam() {
  stopping_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  for (auto& w : workers_) w.join();
}

void WorkerTeam::run(const std::function<void(int)>& task) {
  if (workers_.empty()) {
    task(0);
    return;
  }
  task_ = &task;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  task(0);
  wait_until([&] { return pending_.load(std::memory_order_acquire) == 0; });
}

void WorkerTeam::work(int index) {
  std::uint64_t seen = 0;
  while (true) {
    wait_until([&] { return generation_.load(std::memory_order_acquire) != seen; });
    seen = generation_.load(std::memory_order_acquire);
    if (stopping_.load(std::memory_order_acquire)) return;
    (*task_)(index);
    pending_.fetch_sub(1, std::memory_order_acq_rel);
  }
}

}  // namespace shearcell

// Threads for the loops of one step, alive only during Simulation::run (the engine starts
// no thread that outlives a call). run(tasks, f) calls f(task) for every task index on the
// team, the calling thread included, and returns when all are done. Workers spin briefly
// between steps, then yield, so an oversubscribed machine is not starved.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace shearcell {

class WorkerTeam {
 public:
  explicit WorkerTeam(int threads);
  ~WorkerTeam();
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  /// Calls task(t) for t in [0, size()); t = 0 on the calling thread.
  void run(const std::function<void(int)>& task);

 private:
  void work(int index);

  std::vector<std::thread> workers_;
  const std::function<void(int)>* task_ = nullptr;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stopping_{false};
};

/// The team for `discs` discs when the caller leaves the count open: one thread per
/// kDiscsPerThread discs, at least 1, at most the hardware's threads. On the 2-core machine
/// a second thread gave 0.56x of one at 1024 discs, 0.85x at 16384 and 1.10x at 262144
/// (2026-12-21, docs/data/performance/threads-2026-12-21.txt); with the two-phase pass and
/// the integration on the threads' shares, 1.47-1.57x at 262144 (2026-12-23,
/// threads-2026-12-23.txt); with generated packings numbered along a Z-curve, 1.35-1.75x
/// at 16384 but 0.6-1.2x at 1024, and half hours in which the machine runs two threads
/// slower than one (docs/performance.md, 2026-12-23). So a team is chosen from
/// 2 x 2^17 = 262144 discs.
inline constexpr std::size_t kDiscsPerThread = std::size_t{1} << 17;
int auto_thread_count(std::size_t discs);

/// [begin, end) of part `part` of `parts` equal slices of n items.
inline std::pair<std::size_t, std::size_t> slice(std::size_t n, int part, int parts) {
  const auto p = static_cast<std::size_t>(part), k = static_cast<std::size_t>(parts);
  return {n * p / k, n * (p + 1) / k};
}

}  // namespace shearcell

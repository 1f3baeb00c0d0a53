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
/// kDiscsPerThread discs, at least 1, at most the hardware's threads, and 1 when more than
/// kMaxCrossingShare of the listed pairs would cross between the threads' shares
/// (`crossing_share`, NeighborList::crossing_share for that team): a packing listed in
/// random order, whose every thread reads and hands over the others' discs (0.77x of one
/// thread at 16384 discs, 2026-12-23). On the 2-core machine, on packings numbered along a
/// Z-curve, with the step's sums on the threads' shares, 2 threads against 1 gave
/// 1.24, 1.24, 0.60x at 1024 discs, 1.67, 1.68, 1.10x at 4096 and 1.81, 1.85, 1.59x at
/// 16384 (three rounds, the last in one of the machine's slow half hours for two threads;
/// docs/data/performance/threads-2026-12-24.txt). So a team is chosen from 16384 discs.
inline constexpr std::size_t kDiscsPerThread = 8192;
inline constexpr double kMaxCrossingShare = 0.05;
int auto_thread_count(std::size_t discs, double crossing_share = 0);

/// [begin, end) of part `part` of `parts` equal slices of n items.
inline std::pair<std::size_t, std::size_t> slice(std::size_t n, int part, int parts) {
  const auto p = static_cast<std::size_t>(part), k = static_cast<std::size_t>(parts);
  return {n * p / k, n * (p + 1) / k};
}

}  // namespace shearcell

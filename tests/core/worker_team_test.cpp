// The thread count chosen when the caller leaves it open: one thread where a team would
// not pay (small scenes), more only with enough discs, never more than the machine has.
#include <gtest/gtest.h>

#include <algorithm>
#include <thread>
#include <vector>

#include "worker_team.h"

namespace shearcell {
namespace {

TEST(WorkerTeam, AutomaticThreadCountIsOneForSmallScenesAndGrowsWithTheDiscs) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(auto_thread_count(0), 1);
  EXPECT_EQ(auto_thread_count(1024), 1);  // 2 threads measured 0.60x of one here
  EXPECT_EQ(auto_thread_count(4096), 1);  // and 1.10x in a slow half hour
  EXPECT_EQ(auto_thread_count(16384), std::min(2, hardware));  // and at least 1.59x here
  EXPECT_EQ(auto_thread_count(2 * kDiscsPerThread - 1), 1);
  EXPECT_EQ(auto_thread_count(2 * kDiscsPerThread), std::min(2, hardware));
  EXPECT_EQ(auto_thread_count(std::size_t{1} << 30), hardware);
}

TEST(WorkerTeam, AutomaticThreadCountIsOneWhenTheSharesWouldCutManyPairs) {
  const std::size_t many = std::size_t{1} << 30;
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(auto_thread_count(many, 0.01), hardware);
  EXPECT_EQ(auto_thread_count(many, kMaxCrossingShare), hardware);
  EXPECT_EQ(auto_thread_count(many, 0.06), 1);
  EXPECT_EQ(auto_thread_count(many, 0.5), 1) << "numbered at random";
}

TEST(WorkerTeam, ATeamRunsEveryTaskOnce) {
  WorkerTeam team(auto_thread_count(4 * kDiscsPerThread));
  std::vector<int> runs(static_cast<std::size_t>(team.size()), 0);
  team.run([&](int t) { ++runs[static_cast<std::size_t>(t)]; });
  for (int r : runs) EXPECT_EQ(r, 1);
}

}  // namespace
}  // namespace shearcell

// Prometheus text exposition (names prefixed shearcell_): counters kept here, gauges
// sampled by the caller at scrape time.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace shearcell::server {

struct MetricGauges {
  std::map<std::string, std::int64_t> jobs_by_state;
  std::int64_t queue_length = 0;
  std::int64_t queue_capacity = 0;
  std::int64_t workers = 0;
  std::int64_t workers_busy = 0;
  std::int64_t streams_active = 0;
  std::int64_t streams_cap = 0;
  double uptime_s = 0;
};

class Metrics {
 public:
  void observe_request(const std::string& method, int status, double seconds);
  void count_submitted() { jobs_submitted_.fetch_add(1); }
  void count_finished(const std::string& state);
  void count_resumed() { jobs_resumed_.fetch_add(1); }
  void count_stream_rejected() { streams_rejected_.fetch_add(1); }
  void count_observables() { observables_.fetch_add(1); }
  void count_events() { events_.fetch_add(1); }
  void add_steps(std::int64_t n) { steps_.fetch_add(n); }
  void count_slurm_submission() { slurm_submissions_.fetch_add(1); }
  /// kind: submit (sbatch refused), time_limit, node_failure, slurm_failed, lost, ...
  void count_slurm_failure(const std::string& kind);
  std::string render(const MetricGauges& gauges) const;

 private:
  static constexpr std::array<double, 10> kBuckets{0.001, 0.0025, 0.005, 0.01, 0.025,
                                                   0.05,  0.1,    0.25,  1.0,  5.0};
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, std::uint64_t> requests_;
  std::array<std::uint64_t, kBuckets.size()> bucket_counts_{};
  std::uint64_t duration_count_ = 0;
  double duration_sum_ = 0;
  std::map<std::string, std::uint64_t> finished_;
  std::atomic<std::uint64_t> jobs_submitted_{0}, jobs_resumed_{0}, streams_rejected_{0},
      observables_{0}, events_{0};
  std::atomic<std::int64_t> steps_{0};
  std::atomic<std::uint64_t> slurm_submissions_{0};
  std::map<std::string, std::uint64_t> slurm_failures_;  ///< by kind (guarded by mutex_)
};

}  // namespace shearcell::server

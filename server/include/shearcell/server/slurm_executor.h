// The Slurm executor (--executor slurm): each job is one Slurm batch job running
// shearcell-run-job on a compute node, a sweep one job array. The job directories live
// on the shared filesystem; the node writes the run's events and exit record there
// (node_run_files.h) and a monitor thread here follows them and Slurm's view of the job
// (squeue), turning both into the listener's calls. Nothing runs in this process, so a
// daemon restart re-attaches to the jobs instead of interrupting them: slurm.json in the
// job directory records the Slurm job id (fsync'd) before a submission is acknowledged.
#pragma once

#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "shearcell/server/executor.h"
#include "shearcell/server/metrics.h"
#include "shearcell/server/server_config.h"

namespace shearcell::server {

class SlurmExecutor : public Executor {
 public:
  /// config.slurm.partition and .runner must be resolved (Service::start does it).
  SlurmExecutor(const ServerConfig& config, JobListener& listener, Metrics& metrics);
  /// Before the start: resolves the partition (sinfo) and the runner (beside this
  /// executable unless --slurm-runner); false with a message when Slurm is unusable.
  static bool prepare(ServerConfig& config, std::string& error);
  ~SlurmExecutor() override;

  void start() override;
  SubmitResult submit(JobSpec spec, bool force) override;
  bool reattach(const JobSpec& spec) override;
  void begin_batch() override;
  void end_batch() override;
  CancelResult cancel(const std::string& id) override;
  ExecutionState poll(const std::string& id) const override;
  std::size_t queued() const override;
  std::size_t running() const override;
  std::size_t capacity() const override { return config_.max_queue; }
  int workers() const override { return 0; }
  /// Stops following; the Slurm jobs go on and the next start re-attaches to them.
  void shutdown() override;

  struct Tracked;

 private:
  void submit_group(std::vector<JobSpec> specs);
  void monitor();
  void tick();
  void follow(Tracked& t);
  void finish(Tracked& t, const std::string& state, const std::string& reason);
  std::vector<std::string> sbatch_options(const std::string& name) const;

  const ServerConfig& config_;
  JobListener& listener_;
  Metrics& metrics_;
  mutable std::mutex mutex_;  ///< guards jobs_, held_, batching_ (never held calling out)
  std::map<std::string, std::shared_ptr<Tracked>> jobs_;
  std::vector<JobSpec> held_;
  bool batching_ = false;
  std::atomic<bool> stopping_{false};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::thread monitor_;
};

}  // namespace shearcell::server

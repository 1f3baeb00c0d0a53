// Where jobs run. The HTTP side only submits, cancels and polls specs; the local worker
// pool is the default implementation, and a batch-system executor (Slurm, ...) can take
// its place behind this interface without touching the API code.
#pragma once

#include <cstddef>
#include <string>

#include "shearcell/server/job_spec.h"

namespace shearcell::server {

enum class SubmitResult { accepted, queue_full, shutting_down };
enum class CancelResult { removed_from_queue, signalled, unknown };
enum class ExecutionState { queued, running, unknown };

class Executor {
 public:
  virtual ~Executor() = default;
  virtual void start() = 0;
  /// force: queue even beyond the limit (jobs recovered at start were already accepted).
  virtual SubmitResult submit(JobSpec spec, bool force = false) = 0;
  /// A job recovered from the store that may still run outside this process (a Slurm
  /// job): follow it and return true instead of being submitted again.
  virtual bool reattach(const JobSpec& spec) {
    (void)spec;
    return false;
  }
  /// Submissions between these calls may run as one unit (a Slurm job array): a sweep.
  virtual void begin_batch() {}
  virtual void end_batch() {}
  /// A queued job is removed (never reported); a running one is asked to stop and reports
  /// cancelled through the listener.
  virtual CancelResult cancel(const std::string& id) = 0;
  virtual ExecutionState poll(const std::string& id) const = 0;
  virtual std::size_t queued() const = 0;
  virtual std::size_t running() const = 0;
  virtual std::size_t capacity() const = 0;  ///< queue slots
  virtual int workers() const = 0;
  /// Stops taking jobs, interrupts running ones (they checkpoint and report interrupted),
  /// and returns when every worker has finished. Queued jobs stay queued in the store.
  virtual void shutdown() = 0;
};

}  // namespace shearcell::server

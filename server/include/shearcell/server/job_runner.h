// Runs one job on the calling (worker) thread: builds or resumes the Simulation, records
// it through run::RunRecorder (trajectory, checkpoints, and the run's analysis, which the
// recorder rebuilds on a resume exactly as for the CLI) and forwards progress and
// observables to the listener.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>

#include "shearcell/server/job_spec.h"

namespace shearcell::server {

class JobRunner {
 public:
  /// interrupting: set by a daemon shutdown, so a cancelled run reports interrupted.
  static RunOutcome run(const JobSpec& spec, JobListener& listener, CancelToken& cancel,
                        const std::atomic<bool>& interrupting, int threads);
};

}  // namespace shearcell::server

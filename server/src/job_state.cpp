#include "shearcell/server/job_state.h"

namespace shearcell::server {

const char* to_string(JobState s) {
  switch (s) {
    case JobState::queued:
      return "queued";
    case JobState::running:
      return "running";
    case JobState::cancelling:
      return "cancelling";
    case JobState::succeeded:
      return "succeeded";
    case JobState::failed:
      return "failed";
    case JobState::cancelled:
      return "cancelled";
  }
  return "failed";
}

std::optional<JobState> parse_job_state(const std::string& s) {
  for (JobState v : {JobState::queued, JobState::running, JobState::cancelling, JobState::succeeded,
                     JobState::failed, JobState::cancelled}) {
    if (s == to_string(v)) return v;
  }
  return std::nullopt;
}

}  // namespace shearcell::server

// Job states of service.md: queued -> running -> succeeded | failed, queued -> failed,
// queued | running -> cancelling -> cancelled.
#pragma once

#include <optional>
#include <string>

namespace shearcell::server {

enum class JobState { queued, running, cancelling, succeeded, failed, cancelled };

const char* to_string(JobState s);
std::optional<JobState> parse_job_state(const std::string& s);
inline bool is_terminal(JobState s) {
  return s == JobState::succeeded || s == JobState::failed || s == JobState::cancelled;
}

}  // namespace shearcell::server

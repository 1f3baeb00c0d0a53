#include "shearcell/server/failure_kind.h"

namespace shearcell::server {

const char* to_string(FailureKind kind) {
  switch (kind) {
    case FailureKind::invalid_scene:
      return "invalid_scene";
    case FailureKind::numerical_instability:
      return "numerical_instability";
    case FailureKind::resource_limit:
      return "resource_limit";
    case FailureKind::internal:
      return "internal";
    case FailureKind::interrupted:
      return "interrupted";
    case FailureKind::cancelled:
      return "cancelled";
    case FailureKind::time_limit:
      return "time_limit";
    case FailureKind::node_failure:
      return "node_failure";
    case FailureKind::out_of_memory:
      return "out_of_memory";
    case FailureKind::preempted:
      return "preempted";
    case FailureKind::slurm_failed:
      return "slurm_failed";
    case FailureKind::slurm_boot_fail:
      return "slurm_boot_fail";
    case FailureKind::slurm_deadline:
      return "slurm_deadline";
    case FailureKind::slurm_submit:
      return "slurm_submit";
    case FailureKind::lost:
      return "lost";
  }
  return "internal";
}

std::optional<FailureKind> failure_kind_from_string(std::string_view text) {
  for (int i = 0; i <= static_cast<int>(FailureKind::last); ++i) {
    const auto kind = static_cast<FailureKind>(i);
    if (text == to_string(kind)) return kind;
  }
  return std::nullopt;
}

Failure make_failure(FailureKind kind, std::string message, std::string hint) {
  Failure f;
  f.kind = to_string(kind);
  f.message = std::move(message);
  f.hint = std::move(hint);
  return f;
}

}  // namespace shearcell::server

// Why a job failed: the `kind` of a failed job's error object (service.md "Jobs",
// api/openapi.yaml Error.kind, docs/cluster.md for the Slurm kinds). The strings are a
// contract on the wire and on disk (status.json, exit-N.json): one table holds them.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "shearcell/simulation.h"

namespace shearcell::server {

enum class FailureKind {
  // From the engine (core's Failure::kind):
  invalid_scene,
  numerical_instability,
  resource_limit,  ///< a service limit while running (--max-job-seconds, --max-disk, disk full)
  internal,
  // From the service:
  interrupted,  ///< a restart could not continue the job (no usable scene or checkpoint)
  cancelled,    ///< cancelled outside the service (scancel); the reason is the message
  // From the Slurm executor:
  time_limit,
  node_failure,
  out_of_memory,
  preempted,
  slurm_failed,  ///< FAILED without an exit record, or a Slurm end state with no kind of its own
  slurm_boot_fail,
  slurm_deadline,
  slurm_submit,  ///< sbatch refused the job
  lost,          ///< Slurm forgot the job and it left no exit record
  last = lost,   ///< keep on the last kind: tests walk every kind up to it
};

const char* to_string(FailureKind kind);
/// The kind a stored or reported string names; nothing for a string no kind has.
std::optional<FailureKind> failure_kind_from_string(std::string_view text);

/// The engine's failure record with the kind's string.
Failure make_failure(FailureKind kind, std::string message, std::string hint = {});

}  // namespace shearcell::server

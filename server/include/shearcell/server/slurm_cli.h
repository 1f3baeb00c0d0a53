// The Slurm commands the executor uses (sbatch, squeue, scancel, sinfo), run as child
// processes without a shell, and the parsing of what they print. The commands read the
// cluster from their usual configuration (SLURM_CONF or /etc/slurm), inherited from the
// daemon's environment.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace shearcell::server {

struct CommandResult {
  int exit_code = -1;  ///< -1: could not be started or timed out
  std::string out, err;
  bool ok() const { return exit_code == 0; }
  /// The first line of stderr (or of stdout), for messages.
  std::string message() const;
};

/// One line of `squeue -o "%i|%T|%r"`: a job (or array task, "12_3") and its state.
struct SlurmJobState {
  std::string state;   ///< PENDING, RUNNING, COMPLETING, COMPLETED, FAILED, TIMEOUT, ...
  std::string reason;  ///< Slurm's reason (None, Resources, NonZeroExitCode, ...)
};

class SlurmCli {
 public:
  /// Runs argv[0] (looked up in PATH) with a timeout; stdin is /dev/null.
  static CommandResult run(const std::vector<std::string>& argv, double timeout_s = 30);

  /// sbatch --parsable ARGS: the job id, or nullopt with the reason in `error`.
  static std::optional<std::string> sbatch(const std::vector<std::string>& args,
                                           std::string& error);
  /// Every job of this user that slurmctld still knows (it forgets finished ones after
  /// MinJobAge), by id; nullopt when squeue fails (the controller is unreachable).
  static std::optional<std::map<std::string, SlurmJobState>> squeue_mine();
  /// The id of this user's job with this name, if slurmctld knows one.
  static std::optional<std::string> find_by_name(const std::string& name);
  static CommandResult scancel(const std::string& job_id);
  /// The partition to submit to: `requested` if it exists, "" = the default one; nullopt
  /// with a message when sinfo fails or the partition does not exist.
  static std::optional<std::string> resolve_partition(const std::string& requested,
                                                      std::string& error);

  /// Parses squeue's "%i|%T|%r" lines.
  static std::map<std::string, SlurmJobState> parse_squeue(const std::string& text);
  /// True once Slurm is done with the job (COMPLETING is not done: its processes may
  /// still be writing their checkpoint).
  static bool is_final(const std::string& state);
};

}  // namespace shearcell::server

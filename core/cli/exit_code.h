// The exit codes of `shearcell`, documented in `shearcell --help` and docs/cli.md.
#pragma once

namespace shearcell::cli {

enum ExitCode : int {
  exit_ok = 0,
  exit_run_failed = 1,  ///< the run failed (numerical instability, a compression cap, ...)
  exit_usage = 2,       ///< bad command line or invalid scene
  exit_io = 3,          ///< a file could not be read or written
  exit_cancelled = 130  ///< SIGINT / SIGTERM: checkpointed, resumable
};

inline constexpr const char* exit_codes_help =
    "Exit codes:\n"
    "  0    success\n"
    "  1    the run failed (numerical instability, compression cap, ...): see the diagnostic\n"
    "  2    usage error or invalid scene\n"
    "  3    I/O error (a file could not be read or written)\n"
    "  130  cancelled by SIGINT/SIGTERM; the run was checkpointed and can be resumed\n";

}  // namespace shearcell::cli

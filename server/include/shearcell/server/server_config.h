// Every knob of shearcelld, with the defaults the README and /v1/service-info report.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shearcell::server {

/// The Slurm executor's knobs (--executor slurm): jobs run as Slurm jobs whose job
/// directories live in shared_dir, which every node sees.
struct SlurmConfig {
  std::string shared_dir;               ///< the job store (replaces --data-dir)
  std::string partition;                ///< "" = the cluster's default partition
  std::string account;                  ///< "" = the user's default account
  std::string time_limit = "01:00:00";  ///< sbatch --time
  double poll_s = 2;                    ///< squeue interval and event-file follow interval
  std::string runner;  ///< shearcell-run-job on the nodes; "" = the one beside shearcelld
};

struct ServerConfig {
  std::string bind = "127.0.0.1";  ///< loopback by default: opening the service is a choice
  int port = 8080;                 ///< 0 = ephemeral (the actual port is logged at start)
  std::string data_dir = "./data";
  int workers = 1;          ///< simulations running at once
  int threads_per_job = 1;  ///< engine threads of each simulation
  int worker_nice = 10;     ///< nice levels the simulation threads run below the HTTP threads
  bool allow_oversubscribe = false;
  std::string token_file;      ///< "" = no authentication
  std::string token;           ///< read from token_file at start
  std::size_t max_queue = 64;  ///< queued (not yet running) jobs before 503
  std::int64_t max_particles = 200'000;
  std::int64_t max_steps = 100'000'000;  ///< per stage, as written in the scene
  /// The scene's estimated steps over all stages and its estimated output (trajectory,
  /// observables, checkpoint), from its stages, intervals and the time step
  /// (shearcell::estimate_work); beyond either the submission is refused with 422.
  double max_scene_steps = 1e9;
  double max_output_bytes = 1e10;
  double max_job_seconds = 7 * 86400.0;  ///< wall clock of one run; 0 = unbounded
  std::size_t max_body_bytes = 16u << 20;
  int max_streams = 12;   ///< concurrent event streams and long-polls; < http_threads
  int http_threads = 16;  ///< cpp-httplib pool size (one thread per connection)
  /// A request's headers must arrive within this (slow clients lose their thread), and
  /// one client address holds at most this many connections (GuardedServer).
  double header_timeout_s = 5;
  double body_timeout_s = 10;  ///< from a request's complete headers to the end of its body
  int max_connections_per_client = 8;
  double retain_days = 0;      ///< 0 = keep finished jobs until deleted
  std::uint64_t max_disk = 0;  ///< bytes; 0 = unbounded
  std::string log_level = "info";
  double heartbeat_s = 5;          ///< stream heartbeat interval (frees threads of dead clients)
  double max_wait_s = 30;          ///< upper bound of the observables long-poll
  std::string web_dir;             ///< the built dashboard; "" = found next to the executable
  SlurmConfig slurm;               ///< used with executor == "slurm" (docs/cluster.md)
  std::string executor = "local";  ///< local (worker threads here) or slurm
};

/// Result of reading argv: a config, or a message (and whether it was --help).
struct ParsedCommandLine {
  std::optional<ServerConfig> config;
  std::string message;
  bool help = false;
};

/// Parses and validates (ranges, stream cap below the pool, cores, token file).
ParsedCommandLine parse_command_line(const std::vector<std::string>& args,
                                     unsigned hardware_threads);

std::string usage_text();

}  // namespace shearcell::server

// The files through which a job runs on another machine (a Slurm compute node) and the
// daemon follows it, all in the job's directory on the shared filesystem:
//   run.json               what to run (the daemon writes it before submitting);
//   node-<attempt>.ndjson  the run's events, appended by the node in the event log's line
//                          format ({seq, type, time, data}; types started, progress,
//                          observables, log), followed by the daemon;
//   exit-<attempt>.json    the outcome, written atomically by the node when the run ends
//                          (the record that survives Slurm forgetting the job);
//   analysis-partial.json  the running job's analysis so far (every few seconds), which
//                          GET /v1/jobs/{id}/analysis serves while the job runs elsewhere.
// One attempt is one submission: a resume is a new attempt with fresh files.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/server/durable_file.h"
#include "shearcell/server/event_log.h"
#include "shearcell/server/job_spec.h"

namespace shearcell::server {

struct NodeRun {
  JobSpec spec;  ///< job_dir is where run.json was found
  int attempt = 1;
  int threads = 1;
};

class NodeRunFiles {
 public:
  static std::string run_path(const std::string& job_dir);
  static std::string events_path(const std::string& job_dir, int attempt);
  static std::string exit_path(const std::string& job_dir, int attempt);
  static std::string partial_analysis_path(const std::string& job_dir);

  static void write_run(const JobSpec& spec, int attempt, int threads);
  /// Reads and checks run.json of job_dir (the scene is parsed again); a message on error.
  static std::optional<NodeRun> read_run(const std::string& job_dir, std::string& error);

  static void write_exit(const std::string& job_dir, int attempt, const RunOutcome& outcome);
  static std::optional<RunOutcome> read_exit(const std::string& job_dir, int attempt);
};

/// The node's side of node-<attempt>.ndjson.
class NodeEventWriter {
 public:
  bool open(const std::string& path);
  void append(const std::string& type, nlohmann::json data);

 private:
  AppendFile file_;
  std::int64_t seq_ = 0;
};

/// The daemon's side: the complete lines written since the last call (a line the node is
/// still writing waits for the next call).
class NodeEventReader {
 public:
  explicit NodeEventReader(std::string path) : path_(std::move(path)) {}
  std::vector<Event> read_new();

 private:
  std::string path_;
  std::uint64_t offset_ = 0;
};

}  // namespace shearcell::server

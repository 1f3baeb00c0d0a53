// shearcell-run-job: runs one shearcelld job on the machine it is started on (a Slurm
// compute node), from the job directory on the shared filesystem. It runs the job through
// the same JobRunner as the daemon's local workers, so the trajectory, checkpoints,
// analysis and resume behave identically; what the daemon would log it writes to
// node-<attempt>.ndjson, and the outcome to exit-<attempt>.json (node_run_files.h).
// SIGTERM or SIGINT (scancel, the time limit) stops the run at the next step with a
// checkpoint, so POST /v1/jobs/{id}/resume can continue it.
#include <pthread.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "shearcell/analysis/run_analysis.h"
#include "shearcell/server/job_runner.h"
#include "shearcell/server/node_run_files.h"
#include "shearcell/version.h"

namespace {

using namespace shearcell;
using namespace shearcell::server;

const char* const usage =
    "usage: shearcell-run-job JOB_DIR\n"
    "       shearcell-run-job --array-list FILE   (line $SLURM_ARRAY_TASK_ID + 1 is JOB_DIR)\n"
    "Runs the shearcelld job described by JOB_DIR/run.json; shearcelld --executor slurm\n"
    "submits it. Exit 0 succeeded, 1 failed, 2 bad invocation, 130 stopped by a signal.\n";

// The node's listener: everything goes to the attempt's event file.
class FileListener : public JobListener {
 public:
  FileListener(NodeEventWriter& out, std::string job_dir)
      : out_(out), job_dir_(std::move(job_dir)) {}
  std::optional<Failure> admit(const std::string&) override { return std::nullopt; }
  void on_started(const std::string&, std::shared_ptr<analysis::RunAnalysis> live) override {
    live_ = std::move(live);
    out_.append("started", {{"version", shearcell::version_string()}});
  }
  void on_progress(const std::string&, const nlohmann::json& p) override {
    out_.append("progress", p);
    write_partial_analysis();
  }
  void on_observables(const std::string&, const nlohmann::json& r) override {
    out_.append("observables", r);
  }
  void on_log(const std::string&, const std::string& line) override {
    out_.append("log", {{"message", line}});
  }
  void on_finished(const std::string&, const RunOutcome&) override {}

 private:
  // The daemon has no RunAnalysis of a job that runs here: it serves this file instead.
  void write_partial_analysis() {
    const auto now = std::chrono::steady_clock::now();
    if (!live_ || now - last_partial_ < std::chrono::seconds(5) || live_->sheared_strain() <= 0)
      return;
    last_partial_ = now;
    try {
      DurableFile::write_atomic(NodeRunFiles::partial_analysis_path(job_dir_),
                                analysis::to_json(live_->finish()).dump() + "\n");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "shearcell-run-job: partial analysis not written: %s\n", e.what());
    }
  }

  NodeEventWriter& out_;
  const std::string job_dir_;
  std::shared_ptr<analysis::RunAnalysis> live_;
  std::chrono::steady_clock::time_point last_partial_{};
};

std::string array_entry(const std::string& list) {
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (!task) return {};
  const long index = std::strtol(task, nullptr, 10);
  std::ifstream in(list);
  std::string line;
  for (long i = 0; std::getline(in, line); ++i)
    if (i == index) return line;
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  std::string job_dir;
  if (argc == 2 && std::string(argv[1]) != "--help") {
    job_dir = argv[1];
  } else if (argc == 3 && std::string(argv[1]) == "--array-list") {
    job_dir = array_entry(argv[2]);
    if (job_dir.empty()) {
      std::fprintf(stderr, "shearcell-run-job: no line %s in %s\n",
                   std::getenv("SLURM_ARRAY_TASK_ID") ? std::getenv("SLURM_ARRAY_TASK_ID")
                                                      : "(SLURM_ARRAY_TASK_ID unset)",
                   argv[2]);
      return 2;
    }
  } else {
    std::fputs(usage, argc == 2 ? stdout : stderr);
    return argc == 2 ? 0 : 2;
  }
  std::string error;
  auto run = NodeRunFiles::read_run(job_dir, error);
  if (!run) {
    std::fprintf(stderr, "shearcell-run-job: %s\n", error.c_str());
    return 2;
  }
  // Signals are taken on one thread by sigwait; the engine threads never see them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  CancelToken cancel;
  std::thread([&signals, &cancel] {
    int sig = 0;
    sigwait(&signals, &sig);
    std::fprintf(stderr, "shearcell-run-job: signal %d: stopping with a checkpoint\n", sig);
    cancel.request();
  }).detach();

  NodeEventWriter events;
  const std::string events_path = NodeRunFiles::events_path(job_dir, run->attempt);
  if (!events.open(events_path)) {
    std::fprintf(stderr, "shearcell-run-job: cannot write %s\n", events_path.c_str());
    return 2;
  }
  FileListener listener(events, job_dir);
  const std::atomic<bool> interrupting{false};
  std::fprintf(stderr, "shearcell-run-job %s: job %s attempt %d, %d thread(s)\n",
               shearcell::version_string(), run->spec.id.c_str(), run->attempt, run->threads);
  RunOutcome outcome = JobRunner::run(run->spec, listener, cancel, interrupting, run->threads);
  NodeRunFiles::write_exit(job_dir, run->attempt, outcome);
  switch (outcome.kind) {
    case RunOutcome::Kind::succeeded:
      return 0;
    case RunOutcome::Kind::cancelled:
    case RunOutcome::Kind::interrupted:
      return 130;
    case RunOutcome::Kind::failed:
      if (outcome.failure)
        std::fprintf(stderr, "shearcell-run-job: failed: %s: %s\n", outcome.failure->kind.c_str(),
                     outcome.failure->message.c_str());
      return 1;
  }
  return 1;
}

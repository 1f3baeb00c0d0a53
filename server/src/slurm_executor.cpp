#include "shearcell/server/slurm_executor.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "shearcell/server/daemon_log.h"
#include "shearcell/server/durable_file.h"
#include "shearcell/server/failure_kind.h"
#include "shearcell/server/node_run_files.h"
#include "shearcell/server/slurm_cli.h"

namespace shearcell::server {
namespace fs = std::filesystem;

namespace {

/// slurm.json: the current attempt's submission. Written (fsync'd) with an empty
/// slurm_id before sbatch and with the id after it: a daemon killed in between finds the
/// job by its unique name instead of submitting it twice.
struct SubmissionRecord {
  int attempt = 0;
  std::string name;                     ///< --job-name, unique per job and attempt (or per array)
  int array_index = -1;                 ///< this job's task in the array, or -1
  std::string slurm_id;                 ///< "123" or "123_4"; "" until sbatch answered
  std::string output;                   ///< the batch job's stdout/stderr file
  std::int64_t observables_before = 0;  ///< records the event log held at submission

  static std::string path(const std::string& dir) {
    return (fs::path(dir) / "slurm.json").string();
  }
  static std::optional<SubmissionRecord> read(const std::string& dir) {
    std::string text;
    if (!DurableFile::read(path(dir), text)) return std::nullopt;
    const auto doc = nlohmann::json::parse(text, nullptr, false);
    if (doc.is_discarded() || !doc.is_object()) return std::nullopt;
    SubmissionRecord r;
    r.attempt = doc.value("attempt", 0);
    r.name = doc.value("name", "");
    r.array_index = doc.value("array_index", -1);
    r.slurm_id = doc.value("slurm_id", "");
    r.output = doc.value("output", "");
    r.observables_before = doc.value("observables_before", std::int64_t{0});
    return r;
  }
  void write(const std::string& dir) const {
    const nlohmann::json doc = {
        {"attempt", attempt},         {"name", name},
        {"array_index", array_index}, {"slurm_id", slurm_id},
        {"output", output},           {"observables_before", observables_before},
        {"written_at", rfc3339_now()}};
    DurableFile::write_atomic(path(dir), doc.dump(2) + "\n");
  }
};

/// follow-<attempt>.json: the last node event forwarded. Best effort (no fsync): after a
/// SIGKILL it is there; after a power loss the observables count still prevents doubles.
std::string follow_path(const std::string& dir, int attempt) {
  return (fs::path(dir) / ("follow-" + std::to_string(attempt) + ".json")).string();
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// The last non-empty line of the batch job's output (the runner's own diagnostic).
std::string last_output_line(const std::string& path) {
  std::string text;
  if (path.empty() || !DurableFile::read(path, text)) return {};
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  const auto nl = text.rfind('\n');
  std::string line = nl == std::string::npos ? text : text.substr(nl + 1);
  return line.size() > 300 ? line.substr(0, 300) : line;
}

}  // namespace

struct SlurmExecutor::Tracked {
  std::string id, dir;
  SubmissionRecord record;
  std::string submit_error;  ///< sbatch refused: reported as failed by the monitor
  std::unique_ptr<NodeEventReader> reader;
  std::atomic<bool> started{false};
  std::atomic<bool> cancel_requested{false};
  std::int64_t skip_observables = 0;  ///< re-attached: already in the event log
  std::int64_t forwarded_seq = 0;     ///< node events up to here are in the event log
  std::int64_t saved_seq = 0;
  std::chrono::steady_clock::time_point unseen_since{};  ///< squeue did not list it
};

bool SlurmExecutor::prepare(ServerConfig& config, std::string& error) {
  auto partition = SlurmCli::resolve_partition(config.slurm.partition, error);
  if (!partition) return false;
  config.slurm.partition = *partition;
  if (config.slurm.runner.empty()) {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    config.slurm.runner = (self.parent_path() / "shearcell-run-job").string();
  }
  if (::access(config.slurm.runner.c_str(), X_OK) != 0) {
    error = "the job runner " + config.slurm.runner +
            " is not an executable file; install shearcell-run-job beside shearcelld (the "
            "same path on every node) or pass --slurm-runner PATH";
    return false;
  }
  return true;
}

SlurmExecutor::SlurmExecutor(const ServerConfig& config, JobListener& listener, Metrics& metrics)
    : config_(config), listener_(listener), metrics_(metrics) {}

SlurmExecutor::~SlurmExecutor() {
  shutdown();
}

void SlurmExecutor::start() {
  DurableFile::make_dir((fs::path(config_.slurm.shared_dir) / "arrays").string());
  monitor_ = std::thread([this] { monitor(); });
}

void SlurmExecutor::shutdown() {
  stopping_.store(true);
  wake_.notify_all();
  if (monitor_.joinable()) monitor_.join();
}

std::vector<std::string> SlurmExecutor::sbatch_options(const std::string& name) const {
  std::vector<std::string> o{"--job-name=" + name, "--partition=" + config_.slurm.partition,
                             "--time=" + config_.slurm.time_limit,
                             "--cpus-per-task=" + std::to_string(config_.threads_per_job),
                             "--ntasks=1",
                             // A requeued batch job would rerun the attempt from its start.
                             "--no-requeue", "--chdir=" + config_.slurm.shared_dir};
  if (!config_.slurm.account.empty()) o.push_back("--account=" + config_.slurm.account);
  return o;
}

SubmitResult SlurmExecutor::submit(JobSpec spec, bool force) {
  if (stopping_.load()) return SubmitResult::shutting_down;
  if (!force && queued() >= config_.max_queue) return SubmitResult::queue_full;
  {
    std::lock_guard lock(mutex_);
    if (batching_) {
      held_.push_back(std::move(spec));
      return SubmitResult::accepted;
    }
  }
  std::vector<JobSpec> one;
  one.push_back(std::move(spec));
  submit_group(std::move(one));
  return SubmitResult::accepted;
}

void SlurmExecutor::begin_batch() {
  std::lock_guard lock(mutex_);
  batching_ = true;
}

void SlurmExecutor::end_batch() {
  std::vector<JobSpec> held;
  {
    std::lock_guard lock(mutex_);
    batching_ = false;
    held.swap(held_);
  }
  if (!held.empty()) submit_group(std::move(held));
}

void SlurmExecutor::submit_group(std::vector<JobSpec> specs) {
  const bool array = specs.size() > 1;
  std::vector<std::shared_ptr<Tracked>> group;
  const std::string array_name = "sc-a" + specs.front().id;
  const std::string array_list =
      (fs::path(config_.slurm.shared_dir) / "arrays" / (array_name + ".txt")).string();
  std::string list_text;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    JobSpec& spec = specs[i];
    auto t = std::make_shared<Tracked>();
    t->id = spec.id;
    t->dir = spec.job_dir;
    const auto previous = SubmissionRecord::read(spec.job_dir);
    t->record.attempt = previous ? previous->attempt + 1 : 1;
    t->record.name = array ? array_name : "sc-" + spec.id + "-" + std::to_string(t->record.attempt);
    t->record.array_index = array ? static_cast<int>(i) : -1;
    t->record.observables_before = spec.logged_observables;
    // The run description and the intent first, durably; then sbatch.
    NodeRunFiles::write_run(spec, t->record.attempt, config_.threads_per_job);
    t->record.write(spec.job_dir);
    t->reader = std::make_unique<NodeEventReader>(
        NodeRunFiles::events_path(spec.job_dir, t->record.attempt));
    list_text += spec.job_dir + "\n";
    group.push_back(std::move(t));
  }
  std::vector<std::string> args = sbatch_options(group.front()->record.name);
  if (array) {
    DurableFile::write_atomic(array_list, list_text);
    args.push_back("--array=0-" + std::to_string(specs.size() - 1));
    args.push_back("--output=" +
                   (fs::path(config_.slurm.shared_dir) / "arrays" / "slurm-%A_%a.out").string());
    args.push_back("--wrap=exec " + shell_quote(config_.slurm.runner) + " --array-list " +
                   shell_quote(array_list));
  } else {
    args.push_back("--output=" + (fs::path(specs.front().job_dir) / "slurm-%j.out").string());
    args.push_back("--wrap=exec " + shell_quote(config_.slurm.runner) + " " +
                   shell_quote(specs.front().job_dir));
  }
  std::string error;
  const auto slurm_id = SlurmCli::sbatch(args, error);
  if (slurm_id) {
    metrics_.count_slurm_submission();
  } else {
    metrics_.count_slurm_failure("submit");
    DaemonLog::write(LogLevel::error, "slurm_submit_failed",
                     {{"job", specs.front().id}, {"jobs", specs.size()}, {"what", error}});
  }
  for (auto& t : group) {
    if (slurm_id) {
      t->record.slurm_id =
          array ? *slurm_id + "_" + std::to_string(t->record.array_index) : *slurm_id;
      t->record.output =
          array ? (fs::path(config_.slurm.shared_dir) / "arrays" /
                   ("slurm-" + *slurm_id + "_" + std::to_string(t->record.array_index) + ".out"))
                      .string()
                : (fs::path(t->dir) / ("slurm-" + *slurm_id + ".out")).string();
      try {
        t->record.write(t->dir);
      } catch (const std::exception& e) {
        // The name still finds the job after a restart; say so and go on following it.
        DaemonLog::write(LogLevel::error, "slurm_record_failed",
                         {{"job", t->id}, {"what", e.what()}});
      }
      listener_.on_log(t->id, "submitted as Slurm job " + t->record.slurm_id + " (attempt " +
                                  std::to_string(t->record.attempt) + ", partition " +
                                  config_.slurm.partition + ")");
      DaemonLog::write(
          LogLevel::info, "slurm_submitted",
          {{"job", t->id}, {"slurm_job", t->record.slurm_id}, {"attempt", t->record.attempt}});
    } else {
      t->submit_error = error;
    }
    std::lock_guard lock(mutex_);
    jobs_[t->id] = t;
  }
  wake_.notify_all();
}

bool SlurmExecutor::reattach(const JobSpec& spec) {
  auto record = SubmissionRecord::read(spec.job_dir);
  if (!record || record->attempt == 0) return false;
  if (record->slurm_id.empty()) {
    // Killed between sbatch and the record: the unique name tells whether it got through.
    const auto found = SlurmCli::find_by_name(record->name);
    if (!found) return false;
    const std::string base = found->substr(0, found->find('_'));
    record->slurm_id =
        record->array_index >= 0 ? base + "_" + std::to_string(record->array_index) : base;
    record->write(spec.job_dir);
  }
  auto t = std::make_shared<Tracked>();
  t->id = spec.id;
  t->dir = spec.job_dir;
  t->record = *record;
  t->reader =
      std::make_unique<NodeEventReader>(NodeRunFiles::events_path(spec.job_dir, record->attempt));
  t->skip_observables =
      std::max<std::int64_t>(0, spec.logged_observables - record->observables_before);
  std::string follow;
  if (DurableFile::read(follow_path(spec.job_dir, record->attempt), follow)) {
    const auto doc = nlohmann::json::parse(follow, nullptr, false);
    if (doc.is_object()) t->saved_seq = t->forwarded_seq = doc.value("seq", std::int64_t{0});
  }
  DaemonLog::write(
      LogLevel::info, "slurm_reattached",
      {{"job", spec.id}, {"slurm_job", record->slurm_id}, {"attempt", record->attempt}});
  std::lock_guard lock(mutex_);
  jobs_[spec.id] = t;
  return true;
}

CancelResult SlurmExecutor::cancel(const std::string& id) {
  std::shared_ptr<Tracked> t;
  {
    std::lock_guard lock(mutex_);
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return CancelResult::unknown;
    t = it->second;
  }
  t->cancel_requested.store(true);
  if (!t->record.slurm_id.empty()) {
    const CommandResult r = SlurmCli::scancel(t->record.slurm_id);
    if (!r.ok())
      DaemonLog::write(LogLevel::warn, "scancel_failed",
                       {{"job", id}, {"slurm_job", t->record.slurm_id}, {"what", r.message()}});
  }
  wake_.notify_all();
  // Slurm reports CANCELLED (the run checkpoints on its SIGTERM); the monitor then
  // reports it.
  return CancelResult::signalled;
}

ExecutionState SlurmExecutor::poll(const std::string& id) const {
  std::lock_guard lock(mutex_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) {
    for (const auto& s : held_)
      if (s.id == id) return ExecutionState::queued;
    return ExecutionState::unknown;
  }
  return it->second->started.load() ? ExecutionState::running : ExecutionState::queued;
}

std::size_t SlurmExecutor::queued() const {
  std::lock_guard lock(mutex_);
  std::size_t n = held_.size();
  for (const auto& [id, t] : jobs_) n += t->started.load() ? 0u : 1u;
  return n;
}

std::size_t SlurmExecutor::running() const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [id, t] : jobs_) n += t->started.load() ? 1u : 0u;
  return n;
}

void SlurmExecutor::monitor() {
  const auto interval = std::chrono::duration<double>(config_.slurm.poll_s);
  while (!stopping_.load()) {
    try {
      tick();
    } catch (const std::exception& e) {
      DaemonLog::write(LogLevel::error, "slurm_monitor_failed", {{"what", e.what()}});
    }
    std::unique_lock lock(wake_mutex_);
    wake_.wait_for(lock, interval, [this] { return stopping_.load(); });
  }
}

void SlurmExecutor::tick() {
  std::vector<std::shared_ptr<Tracked>> all;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, t] : jobs_) all.push_back(t);
  }
  if (all.empty()) return;
  const auto queue = SlurmCli::squeue_mine();
  if (!queue) {
    static std::atomic<int> warned{0};
    if (warned.fetch_add(1) % 30 == 0)
      DaemonLog::write(LogLevel::warn, "squeue_failed",
                       {{"what", "squeue failed; job states are not updated until it answers"}});
  }
  const auto now = std::chrono::steady_clock::now();
  for (const auto& t : all) {
    if (stopping_.load()) return;
    if (!t->submit_error.empty()) {
      finish(*t, "SUBMIT_FAILED", t->submit_error);
      continue;
    }
    follow(*t);
    if (!queue) continue;
    auto it = queue->find(t->record.slurm_id);
    if (it == queue->end()) {
      // Slurm has forgotten it (MinJobAge passed while the daemon was down): the exit
      // record decides, or, after a grace period, it is lost.
      if (t->unseen_since == std::chrono::steady_clock::time_point{}) t->unseen_since = now;
      if (NodeRunFiles::read_exit(t->dir, t->record.attempt) ||
          now - t->unseen_since > std::chrono::seconds(10))
        finish(*t, "UNKNOWN", "");
      continue;
    }
    t->unseen_since = {};
    const SlurmJobState& s = it->second;
    if (s.state == "RUNNING" && !t->started.exchange(true)) listener_.on_started(t->id, nullptr);
    if (SlurmCli::is_final(s.state)) finish(*t, s.state, s.reason);
  }
}

void SlurmExecutor::follow(Tracked& t) {
  for (const Event& e : t.reader->read_new()) {
    if (e.type == "observables" && t.skip_observables > 0) {
      --t.skip_observables;
      continue;
    }
    if (e.seq <= t.forwarded_seq) continue;
    t.forwarded_seq = e.seq;
    if (e.type == "started") {
      if (!t.started.exchange(true)) listener_.on_started(t.id, nullptr);
    } else if (e.type == "progress") {
      listener_.on_progress(t.id, e.data);
    } else if (e.type == "observables") {
      listener_.on_observables(t.id, e.data);
    } else if (e.type == "log") {
      listener_.on_log(t.id, e.data.value("message", ""));
    }
  }
  if (t.forwarded_seq != t.saved_seq) {
    try {
      DurableFile::write_atomic(follow_path(t.dir, t.record.attempt),
                                nlohmann::json({{"seq", t.forwarded_seq}}).dump() + "\n");
      t.saved_seq = t.forwarded_seq;
    } catch (const std::exception&) {
      // Only costs duplicate log lines after a restart.
    }
  }
}

void SlurmExecutor::finish(Tracked& t, const std::string& state, const std::string& reason) {
  if (state != "SUBMIT_FAILED") follow(t);
  const auto exit = NodeRunFiles::read_exit(t.dir, t.record.attempt);
  RunOutcome out;
  if (exit) out = *exit;
  const std::string& sid = t.record.slurm_id;
  const std::string where = "Slurm job " + sid;
  const std::string said = last_output_line(t.record.output);
  const std::string tail = said.empty() ? "" : "; its output ends: " + said;
  const std::string reason_text =
      reason.empty() || reason == "None" ? "" : " (reason " + reason + ")";
  auto fail = [&](FailureKind kind, const std::string& message, const std::string& hint) {
    out.kind = RunOutcome::Kind::failed;
    out.failure = make_failure(kind, message, hint);
    if (kind != FailureKind::slurm_submit) metrics_.count_slurm_failure(to_string(kind));
  };
  const std::string resume_hint =
      "POST /v1/jobs/" + t.id + "/resume continues it from its last checkpoint";
  if (state == "SUBMIT_FAILED") {
    fail(FailureKind::slurm_submit, reason,
         "check --slurm-partition/--slurm-account/--slurm-time-limit against the cluster's "
         "limits (sinfo, sacctmgr), then POST /v1/jobs/" +
             t.id + "/resume");
  } else if (state == "COMPLETED") {
    if (!exit || exit->kind != RunOutcome::Kind::succeeded)
      fail(FailureKind::internal,
           where + " COMPLETED but left no successful exit record in " + t.dir + tail,
           "check that the shared directory is the same path on the nodes");
  } else if (state == "CANCELLED") {
    out.kind = RunOutcome::Kind::cancelled;
    out.failure.reset();
    if (!t.cancel_requested.load()) {
      const std::string message = where +
                                  " was cancelled outside shearcelld (scancel or an "
                                  "administrator)" +
                                  reason_text;
      out.failure = make_failure(FailureKind::cancelled, message, resume_hint);
      listener_.on_log(t.id, message);
    }
  } else if (state == "TIMEOUT") {
    fail(FailureKind::time_limit,
         where + " reached its time limit (--slurm-time-limit " + config_.slurm.time_limit +
             ") at step " + std::to_string(out.cursor.step) +
             (exit ? "; it wrote a checkpoint" : "; it was killed before its exit record"),
         resume_hint + "; raise --slurm-time-limit for longer runs");
  } else if (state == "FAILED" && exit && exit->kind == RunOutcome::Kind::failed) {
    // The run itself failed (numerical instability, ...): its own diagnostic stands.
  } else if (state == "UNKNOWN") {
    if (!exit)
      fail(FailureKind::lost,
           where + " is no longer known to Slurm and left no exit record in " + t.dir +
               " (a node failure, or the daemon was down longer than MinJobAge)" + tail,
           resume_hint);
  } else {
    // FAILED without an exit record, NODE_FAIL, OUT_OF_MEMORY, PREEMPTED, BOOT_FAIL, ...
    // Any other end state (REVOKED, ...) is slurm_failed; the message names the state.
    const FailureKind kind = state == "NODE_FAIL"       ? FailureKind::node_failure
                             : state == "OUT_OF_MEMORY" ? FailureKind::out_of_memory
                             : state == "PREEMPTED"     ? FailureKind::preempted
                             : state == "BOOT_FAIL"     ? FailureKind::slurm_boot_fail
                             : state == "DEADLINE"      ? FailureKind::slurm_deadline
                                                        : FailureKind::slurm_failed;
    fail(kind, where + " ended " + state + reason_text + tail,
         state == "FAILED" ? "see " + t.record.output : resume_hint);
  }
  {
    // Only this attempt: a resume may already have put the next one in its place.
    std::lock_guard lock(mutex_);
    auto it = jobs_.find(t.id);
    if (it != jobs_.end() && it->second.get() == &t) jobs_.erase(it);
  }
  DaemonLog::write(LogLevel::info, "slurm_finished",
                   {{"job", t.id}, {"slurm_job", sid}, {"state", state}, {"reason", reason}});
  listener_.on_finished(t.id, out);
}

}  // namespace shearcell::server

#include "shearcell/server/job_store.h"

#include <algorithm>
#include <filesystem>

#include "shearcell/server/daemon_log.h"
#include "shearcell/server/id_generator.h"

namespace shearcell::server {
namespace fs = std::filesystem;

JobStore::JobStore(std::string data_dir) : data_dir_(std::move(data_dir)) {}

void JobStore::init() {
  DurableFile::make_dir((fs::path(data_dir_) / "jobs").string());
  DurableFile::make_dir((fs::path(data_dir_) / "sweeps").string());
}

std::string JobStore::job_dir(const std::string& id) const {
  return (fs::path(data_dir_) / "jobs" / id).string();
}

std::string JobStore::job_file(const std::string& id, const char* name) const {
  return (fs::path(job_dir(id)) / name).string();
}

void JobStore::create(Job& job) {
  DurableFile::make_dir(job.dir);
  DurableFile::write_atomic(job_file(job.id, "scene.json"), job.scene_doc.dump(2) + "\n");
  {
    std::lock_guard lock(job.mutex);
    save_status(job);
  }
  job.events.open(job_file(job.id, "events.ndjson"));
  job.log_file.open(job_file(job.id, "log.txt"));
  DurableFile::fsync_dir(job.dir);
  DurableFile::fsync_dir((fs::path(data_dir_) / "jobs").string());
}

void JobStore::save_status(const Job& job) {
  DurableFile::write_atomic(
      job_file(job.id, "status.json"),
      job.status_locked().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

std::vector<std::shared_ptr<Job>> JobStore::load_all() {
  std::vector<std::shared_ptr<Job>> jobs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(data_dir_) / "jobs", ec)) {
    const std::string id = entry.path().filename().string();
    if (!entry.is_directory() || !IdGenerator::valid(id, 'j')) continue;
    std::string status_text, scene_text;
    if (!DurableFile::read(job_file(id, "status.json"), status_text) ||
        !DurableFile::read(job_file(id, "scene.json"), scene_text)) {
      DaemonLog::write(LogLevel::warn, "store_skip", {{"job", id}, {"reason", "missing files"}});
      continue;
    }
    auto status = nlohmann::json::parse(status_text, nullptr, false);
    auto scene = nlohmann::json::parse(scene_text, nullptr, false);
    if (status.is_discarded() || scene.is_discarded() || !status.is_object()) {
      DaemonLog::write(LogLevel::warn, "store_skip", {{"job", id}, {"reason", "unreadable"}});
      continue;
    }
    auto job = std::make_shared<Job>(id, job_dir(id));
    job->scene_doc = scene;
    job->state = parse_job_state(status.value("state", "failed")).value_or(JobState::failed);
    job->created_at = status.value("created_at", "");
    job->created_unix = status.value("created_unix", 0.0);
    job->started_at = status.value("started_at", "");
    job->started_unix = status.value("started_unix", 0.0);
    job->finished_at = status.value("finished_at", "");
    job->finished_unix = status.value("finished_unix", 0.0);
    if (status.contains("tags") && status["tags"].is_object())
      for (auto& [k, v] : status["tags"].items())
        if (v.is_string()) job->tags[k] = v.get<std::string>();
    job->idempotency_key = status.value("idempotency_key", "");
    job->body_hash = status.value("body_hash", "");
    job->sweep_id = status.value("sweep_id", "");
    job->packing_path = status.value("packing_path", "");
    job->progress = status.value("progress", nlohmann::json());
    job->error = status.value("error", nlohmann::json());
    job->summary = status.value("summary", nlohmann::json());
    job->resumes = status.value("resumes", 0);
    job->interrupted = status.value("interrupted", false);
    job->events.open(job_file(id, "events.ndjson"));
    job->log_file.open(job_file(id, "log.txt"));
    jobs.push_back(std::move(job));
  }
  std::sort(jobs.begin(), jobs.end(), [](const auto& a, const auto& b) { return a->id < b->id; });
  return jobs;
}

void JobStore::remove(const std::string& id) {
  if (!IdGenerator::valid(id, 'j')) return;
  std::error_code ec;
  fs::remove_all(job_dir(id), ec);
  if (ec)
    DaemonLog::write(LogLevel::warn, "store_remove_failed", {{"job", id}, {"what", ec.message()}});
}

std::uint64_t JobStore::disk_usage() const {
  return DurableFile::tree_size(data_dir_);
}

void JobStore::save_sweep(const std::string& id, const nlohmann::json& doc) {
  DurableFile::write_atomic((fs::path(data_dir_) / "sweeps" / (id + ".json")).string(),
                            doc.dump(2) + "\n");
}

std::vector<nlohmann::json> JobStore::load_sweeps() {
  std::vector<nlohmann::json> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(data_dir_) / "sweeps", ec)) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() != ".json" || !IdGenerator::valid(stem, 's')) continue;
    std::string text;
    if (!DurableFile::read(entry.path().string(), text)) continue;
    auto doc = nlohmann::json::parse(text, nullptr, false);
    if (doc.is_object()) out.push_back(std::move(doc));
  }
  return out;
}

}  // namespace shearcell::server

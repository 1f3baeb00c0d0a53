#include "shearcell/server/job_store.h"

#include <sys/statvfs.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "shearcell/server/daemon_log.h"
#include "shearcell/server/id_generator.h"

namespace shearcell::server {
namespace fs = std::filesystem;
namespace {
const std::string kCreatingPrefix = ".creating-";
}  // namespace

JobStore::JobStore(std::string data_dir) : data_dir_(std::move(data_dir)) {}

void JobStore::init() {
  DurableFile::make_dir((fs::path(data_dir_) / "jobs").string());
  DurableFile::make_dir((fs::path(data_dir_) / "sweeps").string());
  // Folders of creations a crash or a full disk interrupted: never acknowledged.
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(data_dir_) / "jobs", ec)) {
    if (entry.path().filename().string().rfind(kCreatingPrefix, 0) != 0) continue;
    std::error_code rm;
    fs::remove_all(entry.path(), rm);
  }
}

std::string JobStore::job_dir(const std::string& id) const {
  return (fs::path(data_dir_) / "jobs" / id).string();
}

std::string JobStore::job_file(const std::string& id, const char* name) const {
  return (fs::path(job_dir(id)) / name).string();
}

void JobStore::create(Job& job) {
  // Written under a temporary name and renamed into place: a job folder is complete or
  // absent, whatever fails (full disk, no descriptors) or crashes in between.
  const fs::path jobs = fs::path(data_dir_) / "jobs";
  const fs::path tmp = jobs / (kCreatingPrefix + job.id);
  try {
    DurableFile::make_dir(tmp.string());
    DurableFile::write_atomic((tmp / "scene.json").string(), job.scene_doc.dump(2) + "\n");
    {
      std::lock_guard lock(job.mutex);
      DurableFile::write_atomic((tmp / "status.json").string(), status_text(job));
    }
    for (const char* name : {"events.ndjson", "log.txt"})
      if (!AppendFile::append_to((tmp / name).string(), "", false))
        throw StoreError("cannot create " + (tmp / name).string() + ": " + std::strerror(errno),
                         errno);
    DurableFile::fsync_dir(tmp.string());
    if (::rename(tmp.c_str(), job.dir.c_str()) != 0)
      throw StoreError("cannot rename " + tmp.string() + ": " + std::strerror(errno), errno);
    DurableFile::fsync_dir(jobs.string());
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
  job.events.open(job_file(job.id, "events.ndjson"));
  job.log_file.open(job_file(job.id, "log.txt"));
}

std::string JobStore::status_text(const Job& job) {
  return job.status_locked().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void JobStore::save_status(const Job& job) {
  const std::string path = job_file(job.id, "status.json");
  const std::string text = status_text(job);
  try {
    DurableFile::write_atomic(path, text);
  } catch (const StoreError& e) {
    if (e.os_error() != ENOSPC && e.os_error() != EDQUOT) throw;
    // A full disk must not leave a failed job "running" on disk (it would run again):
    // the status is about the same size as before, so rewriting it in place fits.
    DurableFile::overwrite_in_place(path, text);
  }
}

std::vector<std::shared_ptr<Job>> JobStore::load_all(bool repair) {
  std::vector<std::shared_ptr<Job>> jobs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(data_dir_) / "jobs", ec)) {
    const std::string id = entry.path().filename().string();
    if (!entry.is_directory() || !IdGenerator::valid(id, 'j')) continue;
    std::string status_text, scene_text;
    for (auto [name, text] :
         {std::pair{"status.json", &status_text}, {"scene.json", &scene_text}}) {
      if (DurableFile::read(job_file(id, name), *text)) continue;
      // A job that exists but cannot be read now (no descriptors, I/O error) must not be
      // dropped from the registry: refuse to start rather than lose it.
      if (errno != ENOENT)
        throw StoreError("cannot read " + job_file(id, name) + ": " + std::strerror(errno), errno);
    }
    if (status_text.empty() || scene_text.empty()) {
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
    // A finished job's events stay on disk; only unfinished ones are cached.
    const bool finished = is_terminal(job->state);
    job->events.open(job_file(id, "events.ndjson"), !finished, repair);
    job->log_file.open(job_file(id, "log.txt"));
    if (finished) {
      job->kept_scene_name = job->scene_name();
      job->scene_doc = nlohmann::json();
      job->summary = nlohmann::json();
      job->summary_on_disk = true;
    }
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

std::uint64_t JobStore::free_bytes() const {
  struct statvfs fs {};
  if (::statvfs(data_dir_.c_str(), &fs) != 0) return 0;
  return static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
}

std::string JobStore::write_probe() const {
  const std::string probe = (fs::path(data_dir_) / ".write-probe").string();
  try {
    DurableFile::write_atomic(probe, "shearcelld write probe\n");
  } catch (const StoreError& e) {
    return e.what();
  }
  std::error_code ec;
  fs::remove(probe, ec);
  constexpr std::uint64_t kMinFreeBytes = 1u << 20;
  if (free_bytes() < kMinFreeBytes)
    return "the data directory's disk has " + std::to_string(free_bytes()) + " bytes free";
  return {};
}

void JobStore::save_sweep(const std::string& id, const nlohmann::json& doc) {
  DurableFile::write_atomic((fs::path(data_dir_) / "sweeps" / (id + ".json")).string(),
                            doc.dump(2) + "\n");
}

std::vector<nlohmann::json> JobStore::load_sweeps(std::set<std::string>* ids_on_disk) {
  std::vector<nlohmann::json> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(data_dir_) / "sweeps", ec)) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() != ".json" || !IdGenerator::valid(stem, 's')) continue;
    if (ids_on_disk) ids_on_disk->insert(stem);
    std::string text;
    if (!DurableFile::read(entry.path().string(), text)) {
      DaemonLog::write(LogLevel::warn, "store_skip",
                       {{"sweep", stem}, {"reason", std::strerror(errno)}});
      continue;
    }
    auto doc = nlohmann::json::parse(text, nullptr, false);
    if (doc.is_object()) out.push_back(std::move(doc));
  }
  return out;
}

}  // namespace shearcell::server

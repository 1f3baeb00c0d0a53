// The durable job store: DATA_DIR/jobs/<id>/ with scene.json, status.json (replaced
// atomically), events.ndjson (append-only), log.txt, trajectory.h5 and checkpoint.h5;
// DATA_DIR/sweeps/<id>.json for sweeps. Only validated ids reach these paths.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "shearcell/server/job.h"

namespace shearcell::server {

class JobStore {
 public:
  explicit JobStore(std::string data_dir);
  void init();
  const std::string& data_dir() const { return data_dir_; }
  std::string job_dir(const std::string& id) const;
  std::string job_file(const std::string& id, const char* name) const;

  /// Creates the job's folder and files and makes them durable (fsync of the files, the
  /// folder and jobs/) so that a 201 answered afterwards survives a crash. All or nothing:
  /// on failure (StoreError) no folder is left.
  void create(Job& job);
  void save_status(const Job& job);  ///< caller holds job.mutex
  /// Every job found on disk, status and events loaded, oldest first. Scenes are
  /// re-parsed by the caller. Folders that are not jobs are skipped and reported; a job
  /// whose files exist but cannot be read throws StoreError (never silently skipped).
  /// repair = false (read-only mode): a torn event log is read, not rewritten.
  std::vector<std::shared_ptr<Job>> load_all(bool repair = true);
  void remove(const std::string& id);
  std::uint64_t disk_usage() const;
  /// Bytes an unprivileged writer can still use on the data directory's file system.
  std::uint64_t free_bytes() const;
  /// Writes and removes a small file: empty when the store is writable, else why not.
  std::string write_probe() const;

  void save_sweep(const std::string& id, const nlohmann::json& doc);
  /// The readable sweep documents; ids_on_disk gets the id of every sweep file, readable
  /// or not.
  std::vector<nlohmann::json> load_sweeps(std::set<std::string>* ids_on_disk = nullptr);

 private:
  static std::string status_text(const Job& job);  ///< caller holds job.mutex
  std::string data_dir_;
};

}  // namespace shearcell::server

// Parameter sweeps: one base scene, a JSON Pointer, values and seeds -> one job per value
// and seed; the sweep's table aggregates their critical-state averages over seeds and
// fits mu* against the parameter. The routes (sweep_routes.cpp) parse the request; this
// answers sweeps or domain errors (service_error.h).
#pragma once

#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "shearcell/server/job_manager.h"
#include "shearcell/server/job_store.h"
#include "shearcell/server/service_error.h"

namespace shearcell::server {

/// POST /v1/sweeps, parsed and checked field by field (not yet the scenes it makes).
struct SweepRequest {
  nlohmann::json scene;   ///< the base scene
  std::string parameter;  ///< a JSON Pointer into the scene
  nlohmann::json values;  ///< a non-empty array
  nlohmann::json seeds;   ///< as given (null when absent), stored with the sweep
  std::vector<std::optional<std::uint64_t>> seed_list{std::nullopt};  ///< one job per seed
  std::string fit = "none";
  std::map<std::string, std::string> tags;
  std::string idempotency_key;  ///< empty: none
  std::string body_hash;        ///< identifies the body for the idempotency key
};

struct SweepCreation {
  nlohmann::json sweep;   ///< the sweep's view
  bool replayed = false;  ///< the idempotency key's earlier sweep, not a new one
};

struct SweepCancellation {
  nlohmann::json sweep;     ///< the sweep's view after the cancel
  bool cancelling = false;  ///< some job is being cancelled now (else all had finished)
};

class SweepManager {
 public:
  SweepManager(JobManager& jobs, JobStore& store) : jobs_(jobs), store_(store) {}
  /// Loads the stored sweeps; returns the id of every sweep file (readable or not).
  std::set<std::string> recover();
  /// Every job's scene is built and checked before any job exists: all or nothing. A
  /// request with the Idempotency-Key of a stored sweep gets that sweep back (same body)
  /// or idempotency_key_reused (another body), as a job submission does.
  Result<SweepCreation> create(SweepRequest request);
  Result<nlohmann::json> get(const std::string& id) const;
  Result<SweepCancellation> cancel(const std::string& id);
  std::size_t count() const;

  static ServiceError sweep_not_found(const std::string& id);

 private:
  nlohmann::json view(const nlohmann::json& sweep) const;
  /// The answer to a request whose key names a stored sweep; nothing for a new key.
  std::optional<Result<SweepCreation>> replay(const SweepRequest& request) const;

  JobManager& jobs_;
  JobStore& store_;
  mutable std::mutex mutex_;
  std::map<std::string, nlohmann::json> sweeps_;
  std::map<std::string, std::string> idempotency_;  ///< key -> sweep id (guarded by mutex_)
  std::mutex create_mutex_;  ///< capacity check and creation of a sweep's jobs together
};

}  // namespace shearcell::server

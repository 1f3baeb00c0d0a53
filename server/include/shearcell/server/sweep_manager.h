// Parameter sweeps: one base scene, a JSON Pointer, values and seeds -> one job per value
// and seed; the sweep's table aggregates their critical-state averages over seeds and
// fits mu* against the parameter.
#pragma once

#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "shearcell/server/api_result.h"
#include "shearcell/server/job_manager.h"
#include "shearcell/server/job_store.h"

namespace shearcell::server {

class SweepManager {
 public:
  SweepManager(JobManager& jobs, JobStore& store) : jobs_(jobs), store_(store) {}
  /// Loads the stored sweeps; returns the id of every sweep file (readable or not).
  std::set<std::string> recover();
  ApiResult create(const nlohmann::json& body);
  ApiResult get(const std::string& id) const;
  ApiResult cancel(const std::string& id);
  std::size_t count() const;

  static Problem not_found(const std::string& id);

 private:
  nlohmann::json view(const nlohmann::json& sweep) const;

  JobManager& jobs_;
  JobStore& store_;
  mutable std::mutex mutex_;
  std::map<std::string, nlohmann::json> sweeps_;
  std::mutex create_mutex_;  ///< capacity check and creation of a sweep's jobs together
};

}  // namespace shearcell::server

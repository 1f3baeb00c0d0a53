// The HTTP surface of service.md on cpp-httplib: routing, body and query parsing,
// authentication, problem+json errors, streams. Handlers only parse and answer; the job
// work is the JobManager's and the simulations run on the executor's threads.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "shearcell/server/job_manager.h"
#include "shearcell/server/metrics.h"
#include "shearcell/server/server_config.h"
#include "shearcell/server/stream_gate.h"
#include "shearcell/server/sweep_manager.h"

namespace httplib {
class Server;
}

namespace shearcell::server {

class HttpApi {
 public:
  HttpApi(const ServerConfig& config, JobManager& jobs, SweepManager& sweeps, Metrics& metrics,
          StreamGate& gate, std::function<MetricGauges()> gauges);
  /// Routes, handlers and the server settings (pool size, body limit, timeouts, sockets).
  void install(httplib::Server& server);
  /// Ends open streams and long-polls promptly (shutdown).
  void stop_streams() { stopping_.store(true); }

 private:
  const ServerConfig& config_;
  JobManager& jobs_;
  SweepManager& sweeps_;
  Metrics& metrics_;
  StreamGate& gate_;
  std::function<MetricGauges()> gauges_;
  std::atomic<bool> stopping_{false};
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace shearcell::server

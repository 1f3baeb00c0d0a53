// The HTTP surface of service.md on cpp-httplib: the server's settings, authentication,
// request logging, problem+json for errors and unknown methods, and the routes of each
// resource (server/src/*_routes.cpp). Handlers only parse and answer; the job work is the
// JobManager's and the simulations run on the executor's threads.
#pragma once

#include <atomic>
#include <functional>
#include <memory>

#include "shearcell/server/job_manager.h"
#include "shearcell/server/metrics.h"
#include "shearcell/server/server_config.h"
#include "shearcell/server/stream_gate.h"
#include "shearcell/server/sweep_manager.h"

namespace httplib {
class Server;
}

namespace shearcell::server {

struct RouteContext;

class HttpApi {
 public:
  HttpApi(const ServerConfig& config, JobManager& jobs, SweepManager& sweeps, Metrics& metrics,
          StreamGate& gate, std::function<MetricGauges()> gauges);
  ~HttpApi();
  /// Routes, handlers and the server settings (pool size, body limit, timeouts, sockets).
  void install(httplib::Server& server);
  /// Ends open streams and long-polls promptly (shutdown).
  void stop_streams() { stopping_.store(true); }

 private:
  const ServerConfig& config_;
  JobManager& jobs_;
  Metrics& metrics_;
  std::atomic<bool> stopping_{false};
  std::unique_ptr<RouteContext> routes_;  ///< what the resources' handlers use
};

}  // namespace shearcell::server

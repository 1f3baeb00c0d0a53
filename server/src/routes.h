// The service's routes, one installer per resource; HttpApi::install sets up the server
// (settings, authentication, logging, errors, 405s) and calls them.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>

#include "shearcell/server/job_manager.h"
#include "shearcell/server/metrics.h"
#include "shearcell/server/server_config.h"
#include "shearcell/server/stream_gate.h"
#include "shearcell/server/sweep_manager.h"

namespace httplib {
class Server;
}

namespace shearcell::server {

/// What handlers use; it outlives the server (HttpApi owns it).
struct RouteContext {
  const ServerConfig& config;
  JobManager& jobs;
  SweepManager& sweeps;
  Metrics& metrics;
  StreamGate& gate;
  std::function<MetricGauges()> gauges;
  const std::atomic<bool>& stopping;  ///< shutdown: streams and long-polls end
};

/// /v1/jobs, /v1/jobs/{id}, cancel, resume, log, trajectory, analysis (job_routes.cpp).
void install_job_routes(httplib::Server& server, const RouteContext& ctx);
/// /v1/jobs/{id}/events (SSE or NDJSON) and /observables (long-poll) (stream_routes.cpp).
void install_stream_routes(httplib::Server& server, const RouteContext& ctx);
/// /v1/sweeps, /v1/sweeps/{id}, cancel (sweep_routes.cpp).
void install_sweep_routes(httplib::Server& server, const RouteContext& ctx);
/// /healthz, /readyz, /metrics, /v1/service-info (system_routes.cpp).
void install_system_routes(httplib::Server& server, const RouteContext& ctx);

}  // namespace shearcell::server

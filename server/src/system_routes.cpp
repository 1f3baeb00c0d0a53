// The service itself: liveness (/healthz), readiness (/readyz), Prometheus metrics and
// /v1/service-info (versions, executor, limits, queue and stream occupancy).
#include <httplib.h>

#include "http_helpers.h"
#include "routes.h"
#include "shearcell/version.h"

namespace shearcell::server {
namespace {

using httplib::Request;
using httplib::Response;

}  // namespace

void install_system_routes(httplib::Server& server, const RouteContext& ctx) {
  // `auth` lets the dashboard ask for the token before its first call, not after a 401.
  server.Get("/healthz", [&ctx](const Request&, Response& res) {
    send_json(res, 200, {{"status", "ok"}, {"auth", ctx.config.token.empty() ? "none" : "bearer"}});
  });
  // Not ready: 503 shutting-down, read-only, or storage-unavailable (for any store error:
  // a load balancer needs "not now", not the store's own problem type).
  server.Get("/readyz", [&ctx](const Request&, Response& res) {
    std::optional<ServiceError> error = ctx.jobs.intake_error_now();
    if (!error) return send_json(res, 200, {{"status", "ready"}});
    const ProblemType type = problem_type(error->kind);
    const bool storage = error->kind != ErrorKind::shutting_down;
    const char* slug = !storage                              ? "shutting-down"
                       : error->kind == ErrorKind::read_only ? "read-only"
                                                             : "storage-unavailable";
    Problem p = Problem::make(503, slug, storage ? "not ready: " + error->detail : error->detail);
    p.retry_after_s = type.retry_after_s;
    p.send(res);
  });
  server.Get("/metrics", [&ctx](const Request&, Response& res) {
    res.set_content(ctx.metrics.render(ctx.gauges()), "text/plain; version=0.0.4; charset=utf-8");
  });
  server.Get("/v1/service-info", [&ctx](const Request&, Response& res) {
    const MetricGauges g = ctx.gauges();
    send_json(res, 200,
              {{"service", "shearcelld"},
               {"version", shearcell::version_string()},
               {"api_version", "v1"},
               {"versions",
                {{"shearcell", shearcell::version_string()},
                 {"cpp_httplib", CPPHTTPLIB_VERSION},
                 {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                       std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                       std::to_string(NLOHMANN_JSON_VERSION_PATCH)}}},
               {"executor", ctx.config.executor},
               {"slurm", ctx.config.executor != "slurm"
                             ? nlohmann::json()
                             : nlohmann::json{{"partition", ctx.config.slurm.partition},
                                              {"account", ctx.config.slurm.account},
                                              {"time_limit", ctx.config.slurm.time_limit},
                                              {"cpus_per_task", ctx.config.threads_per_job},
                                              {"shared_dir", ctx.config.slurm.shared_dir}}},
               {"workers", ctx.config.workers},
               {"threads_per_job", ctx.config.threads_per_job},
               {"worker_nice", ctx.config.worker_nice},
               {"auth", ctx.config.token.empty() ? "none" : "bearer"},
               {"limits",
                {{"max_queue", ctx.config.max_queue},
                 {"max_particles", ctx.config.max_particles},
                 {"max_steps", ctx.config.max_steps},
                 {"max_scene_steps", ctx.config.max_scene_steps},
                 {"max_output_bytes", ctx.config.max_output_bytes},
                 {"max_job_seconds", ctx.config.max_job_seconds},
                 {"max_body_bytes", ctx.config.max_body_bytes},
                 {"max_streams", ctx.config.max_streams},
                 {"http_threads", ctx.config.http_threads},
                 {"header_timeout_s", ctx.config.header_timeout_s},
                 {"body_timeout_s", ctx.config.body_timeout_s},
                 {"max_connections_per_client", ctx.config.max_connections_per_client},
                 {"max_wait_s", ctx.config.max_wait_s},
                 {"heartbeat_s", ctx.config.heartbeat_s},
                 {"retain_days", ctx.config.retain_days},
                 {"max_disk", ctx.config.max_disk}}},
               {"queue", {{"length", g.queue_length}, {"capacity", g.queue_capacity}}},
               {"streams", {{"active", g.streams_active}, {"cap", g.streams_cap}}},
               {"non_finite_numbers",
                "never written: a record holding one fails the job with numerical_instability"}});
  });
}

}  // namespace shearcell::server

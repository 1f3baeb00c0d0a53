#include "shearcell/server/http_api.h"

#include <sys/socket.h>

#include <httplib.h>
#include <algorithm>
#include <memory>
#include <vector>

#include "dashboard_routes.h"
#include "frame_routes.h"
#include "http_helpers.h"
#include "routes.h"
#include "shearcell/server/daemon_log.h"

namespace shearcell::server {
namespace {

using httplib::Request;
using httplib::Response;
using Clock = std::chrono::steady_clock;

// Request start, for the duration histogram: one request at a time per pooled thread.
thread_local Clock::time_point t_request_start;

}  // namespace

HttpApi::HttpApi(const ServerConfig& config, JobManager& jobs, SweepManager& sweeps,
                 Metrics& metrics, StreamGate& gate, std::function<MetricGauges()> gauges)
    : config_(config),
      jobs_(jobs),
      metrics_(metrics),
      routes_(std::make_unique<RouteContext>(
          RouteContext{config, jobs, sweeps, metrics, gate, std::move(gauges), stopping_})) {}

HttpApi::~HttpApi() = default;

void HttpApi::install(httplib::Server& server) {
  const std::size_t pool = static_cast<std::size_t>(config_.http_threads);
  server.new_task_queue = [pool] { return new httplib::ThreadPool(pool); };
  server.set_payload_max_length(config_.max_body_bytes);
  server.set_read_timeout(10, 0);
  // A dead stream client blocks a write at most this long, then its thread is freed.
  server.set_write_timeout(10, 0);
  server.set_keep_alive_timeout(5);
  server.set_keep_alive_max_count(100);
  server.set_tcp_nodelay(true);
  // The library's default sets SO_REUSEPORT, which lets a second daemon bind the same port
  // silently. SO_REUSEADDR alone still refuses a port that is in use (and allows a quick
  // restart over TIME_WAIT).
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });

  server.set_pre_routing_handler([this](const Request& req, Response& res) {
    t_request_start = Clock::now();
    if (config_.token.empty() || req.path == "/healthz" || is_dashboard_asset_path(req.path))
      return httplib::Server::HandlerResponse::Unhandled;
    if (auto problem = authorization_problem(req, config_.token)) {
      problem->send(res);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  server.set_logger([this](const Request& req, const Response& res) {
    const double s = std::chrono::duration<double>(Clock::now() - t_request_start).count();
    metrics_.observe_request(req.method, res.status, s);
    if (DaemonLog::enabled(LogLevel::debug))
      DaemonLog::write(
          LogLevel::debug, "http",
          {{"method", req.method}, {"path", req.path}, {"status", res.status}, {"seconds", s}});
  });
  // Runs for every status >= 400, including ours: only fill bodies nobody has set.
  server.set_error_handler([](const Request& req, Response& res) {
    if (!res.body.empty() || res.has_header("Content-Type")) return;
    Problem p = Problem::for_status(res.status);
    // The library refuses a method it does not know (FOO, or lower case) with a bare 400.
    static const std::vector<std::string> known{"GET",     "HEAD",    "POST",  "PUT",  "DELETE",
                                                "CONNECT", "OPTIONS", "TRACE", "PATCH"};
    if (res.status == 400 && !req.method.empty() &&
        std::find(known.begin(), known.end(), req.method) == known.end()) {
      const std::string method = req.method.substr(0, 32);
      p.detail = "'" + method +
                 "' is not an HTTP method; this API takes GET, POST and DELETE (methods are "
                 "case-sensitive)";
    }
    p.send(res);
  });
  server.set_exception_handler([](const Request& req, Response& res, const std::exception_ptr& ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    DaemonLog::write(LogLevel::error, "handler_exception", {{"path", req.path}, {"what", what}});
    res.body.clear();
    send_problem(res, 500, "internal", "the request failed inside the service: " + what);
  });

  // Known paths with a method they do not take: 405 with Allow, not the library's 400/404.
  const std::vector<std::pair<std::string, std::string>> allowed{
      {"/healthz", "GET"},
      {"/readyz", "GET"},
      {"/metrics", "GET"},
      {"/v1/service-info", "GET"},
      {"/v1/jobs", "GET, POST"},
      {R"(/v1/jobs/([^/]+))", "GET, DELETE"},
      {R"(/v1/jobs/([^/]+)/cancel)", "POST"},
      {R"(/v1/jobs/([^/]+)/resume)", "POST"},
      {R"(/v1/jobs/([^/]+)/(observables|events|log|trajectory|analysis))", "GET"},
      {R"(/v1/jobs/([^/]+)/frames/([^/]+))", "GET"},
      {"/", "GET"},
      {R"(/ui/([^/]+))", "GET"},
      {"/v1/sweeps", "POST"},
      {R"(/v1/sweeps/([^/]+))", "GET"},
      {R"(/v1/sweeps/([^/]+)/cancel)", "POST"},
  };
  for (const auto& [pattern, allow] : allowed) {
    auto refuse = [allow = allow](const Request& req, Response& res) {
      res.set_header("Allow", allow);
      send_problem(res, 405, "method-not-allowed",
                   req.method + " is not a method of " + req.path + "; allowed: " + allow);
    };
    auto refuse_body = [refuse](const Request& req, Response& res,
                                const httplib::ContentReader& reader) {
      drain_body(req, reader);
      refuse(req, res);
    };
    if (allow.find("GET") == std::string::npos) server.Get(pattern, refuse);
    if (allow.find("POST") == std::string::npos) server.Post(pattern, refuse_body);
    if (allow.find("DELETE") == std::string::npos) server.Delete(pattern, refuse);
    server.Put(pattern, refuse_body);
    server.Patch(pattern, refuse_body);
    server.Options(pattern, refuse);
  }

  install_system_routes(server, *routes_);
  install_job_routes(server, *routes_);
  install_stream_routes(server, *routes_);
  install_frame_routes(server, jobs_);
  install_dashboard_routes(server, config_.web_dir);
  install_sweep_routes(server, *routes_);
}

}  // namespace shearcell::server

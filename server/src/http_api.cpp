#include "shearcell/server/http_api.h"

#include <sys/socket.h>

#include <httplib.h>
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>

#include "dashboard_routes.h"
#include "frame_routes.h"
#include "shearcell/analysis/run_analysis.h"
#include "shearcell/server/daemon_log.h"
#include "shearcell/server/id_generator.h"
#include "shearcell/server/node_run_files.h"
#include "shearcell/version.h"

namespace shearcell::server {
namespace {

using httplib::Request;
using httplib::Response;
using Clock = std::chrono::steady_clock;

constexpr int kMaxJsonDepth = 64;
constexpr const char* kJson = "application/json";

// Request start, for the duration histogram: one request at a time per pooled thread.
thread_local Clock::time_point t_request_start;

void send_json(Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  if (status == 204) return;
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), kJson);
}

void send_result(Response& res, const ApiResult& r) {
  for (const auto& [k, v] : r.headers) res.set_header(k, v);
  if (r.problem) {
    r.problem->send(res);
    return;
  }
  send_json(res, r.status, r.body);
}

void send_problem(Response& res, int status, const std::string& slug, const std::string& detail) {
  Problem::make(status, slug, detail).send(res);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string media_type(const Request& req) {
  std::string ct = lower(req.get_header_value("Content-Type"));
  if (auto semi = ct.find(';'); semi != std::string::npos) ct = ct.substr(0, semi);
  while (!ct.empty() && ct.back() == ' ') ct.pop_back();
  return ct;
}

// Deep nesting would recurse through the codec and dump(); refuse it before parsing.
int nesting_depth(const std::string& text) {
  int depth = 0, max_depth = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
    else if (c == '[' || c == '{')
      max_depth = std::max(max_depth, ++depth);
    else if (c == ']' || c == '}')
      --depth;
  }
  return max_depth;
}

// A POST without Content-Length (curl -X POST) is a valid empty body; the library would
// refuse it with 400 or, through a content reader, wait for EOF.
bool has_body(const Request& req) {
  return (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0") ||
         lower(req.get_header_value("Transfer-Encoding")).find("chunked") != std::string::npos;
}

// Reads and drops a body the route does not use, so the keep-alive stream stays in step.
void drain_body(const Request& req, const httplib::ContentReader& reader) {
  if (has_body(req)) reader([](const char*, std::size_t) { return true; });
}

// The JSON Pointer of the value the parser stopped at (for errors the parser raises
// while reading a value, such as a number beyond double): a SAX pass that tracks the path.
class PointerTracker : public nlohmann::json::json_sax_t {
 public:
  std::string pointer;
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    enter();
    frames_.push_back({true, "", -1});
    return true;
  }
  bool key(string_t& k) override {
    frames_.back().key = k;
    return true;
  }
  bool end_object() override { return leave(); }
  bool start_array(std::size_t) override {
    enter();
    frames_.push_back({false, "", -1});
    return true;
  }
  bool end_array() override { return leave(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::json::exception&) override {
    enter();
    nlohmann::json::json_pointer p;
    for (const auto& f : frames_) p /= f.object ? f.key : std::to_string(f.index);
    pointer = p.to_string();
    return false;
  }

 private:
  struct Frame {
    bool object;
    std::string key;
    long index;
  };
  void enter() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }
  bool value() {
    enter();
    return true;
  }
  bool leave() {
    frames_.pop_back();
    return true;
  }
  std::vector<Frame> frames_;
};

std::string pointer_at_parse_error(const std::string& text) {
  PointerTracker tracker;
  nlohmann::json::sax_parse(text, &tracker);
  return tracker.pointer;
}

// Reads the body itself (content reader) so that a form content type is not parsed as a
// form by the library (which refuses such bodies beyond 8 KiB), then parses JSON.
// `what` names the expected document in the messages ("a scene", "a sweep").
bool read_json_body(const Request& req, Response& res, const httplib::ContentReader& reader,
                    std::size_t max_bytes, const std::string& what, nlohmann::json& doc) {
  const std::string type = media_type(req);
  if (type.rfind("multipart/", 0) == 0) {
    res.set_header("Connection", "close");
    send_problem(res, 415, "unsupported-media-type",
                 "multipart bodies are not accepted; send " + what + " as application/json");
    return false;
  }
  std::string body;
  bool too_large = false;
  const bool ok = !has_body(req) || reader([&](const char* data, std::size_t n) {
    if (body.size() + n > max_bytes) {
      too_large = true;
      return false;
    }
    body.append(data, n);
    return true;
  });
  if (too_large || res.status == 413) {
    Problem p = Problem::make(413, "body-too-large",
                              "the body exceeds " + std::to_string(max_bytes) + " bytes");
    p.limit = std::make_pair(std::string("max_body_bytes"), nlohmann::json(max_bytes));
    res.set_header("Connection", "close");
    p.send(res);
    return false;
  }
  if (!ok) {
    send_problem(res, 400, "bad-request", "the request body could not be read");
    return false;
  }
  const bool json_type = type == "application/json" ||
                         (type.size() > 5 && type.compare(type.size() - 5, 5, "+json") == 0);
  const bool lenient =
      type.empty() || type == "application/x-www-form-urlencoded" || type == "text/plain";
  if (!json_type && !lenient) {
    send_problem(res, 415, "unsupported-media-type",
                 "Content-Type " + type + " is not JSON; send application/json");
    return false;
  }
  if (body.find_first_not_of(" \t\r\n") == std::string::npos) {
    send_problem(res, json_type ? 400 : 415,
                 json_type ? "malformed-json" : "unsupported-media-type",
                 "the body is empty; send " + what + " as application/json");
    return false;
  }
  if (nesting_depth(body) > kMaxJsonDepth) {
    send_problem(res, 400, "malformed-json",
                 "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    return false;
  }
  try {
    doc = nlohmann::json::parse(body);
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond double (1e400): say where it is.
    const std::string pointer = pointer_at_parse_error(body);
    Problem p = Problem::make(400, "malformed-json",
                              "a number is too large for a double at " +
                                  (pointer.empty() ? std::string("the top level") : pointer) +
                                  " (" + e.what() + "); numbers must be finite doubles");
    p.errors.push_back({pointer, "number out of range (beyond ±1.8e308)"});
    p.send(res);
    return false;
  } catch (const nlohmann::json::parse_error& e) {
    if (json_type) {
      send_problem(res, 400, "malformed-json", e.what());
    } else {
      // A form body (curl -d) is read as JSON when it parses as JSON; this one does not.
      send_problem(res, 415, "unsupported-media-type",
                   "the body is not JSON (" + std::string(e.what()) + "); send " + what +
                       " with Content-Type: application/json (curl --json)");
    }
    return false;
  }
  return true;
}

bool parse_i64(const std::string& text, std::int64_t& out) {
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && p == text.data() + text.size();
}

bool parse_seconds(const std::string& text, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(text, &used);
    return used == text.size() && std::isfinite(out);
  } catch (...) {
    return false;
  }
}

Problem invalid_parameter(const std::string& name, const std::string& detail) {
  Problem p = Problem::make(400, "invalid-parameter", name + ": " + detail);
  p.errors.push_back({"", name + ": " + detail});
  return p;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff = static_cast<unsigned char>(diff | (a[i] ^ (i < b.size() ? b[i] : 0)));
  return diff == 0;
}

std::string sse_frame(const EventLine& e) {
  return "id: " + std::to_string(e.seq) + "\nevent: " + e.type + "\ndata: " + e.line + "\n\n";
}

}  // namespace

HttpApi::HttpApi(const ServerConfig& config, JobManager& jobs, SweepManager& sweeps,
                 Metrics& metrics, StreamGate& gate, std::function<MetricGauges()> gauges)
    : config_(config),
      jobs_(jobs),
      sweeps_(sweeps),
      metrics_(metrics),
      gate_(gate),
      gauges_(std::move(gauges)) {}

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
    const std::string auth = req.get_header_value("Authorization");
    // RFC 7235: the scheme is case-insensitive ("bearer" is "Bearer").
    const auto space = auth.find(' ');
    const bool bearer = space != std::string::npos && lower(auth.substr(0, space)) == "bearer";
    const auto token_at = bearer ? auth.find_first_not_of(' ', space) : std::string::npos;
    const std::string token = token_at == std::string::npos ? "" : auth.substr(token_at);
    if (!bearer || !constant_time_equal(token, config_.token)) {
      send_problem(res, 401, "unauthorized",
                   auth.empty() ? "this service needs Authorization: Bearer <token>"
                                : "the bearer token is wrong");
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
        std::find(known.begin(), known.end(), req.method) == known.end())
      p.detail = "'" + req.method.substr(0, 32) +
                 "' is not an HTTP method; this API takes GET, POST and DELETE (methods are "
                 "case-sensitive)";
    p.send(res);
  });
  server.set_exception_handler([](const Request& req, Response& res, std::exception_ptr ep) {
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

  // ---- service ---------------------------------------------------------------------------
  // `auth` lets the dashboard ask for the token before its first call, not after a 401.
  server.Get("/healthz", [this](const Request&, Response& res) {
    send_json(res, 200, {{"status", "ok"}, {"auth", config_.token.empty() ? "none" : "bearer"}});
  });
  server.Get("/readyz", [this](const Request&, Response& res) {
    if (jobs_.draining()) {
      Problem p = Problem::make(503, "shutting-down", "the service is shutting down");
      p.retry_after_s = 5;
      p.send(res);
      return;
    }
    if (auto storage = jobs_.storage_problem_now()) {
      Problem p =
          Problem::make(503, storage->slug == "read-only" ? "read-only" : "storage-unavailable",
                        "not ready: " + storage->detail);
      p.retry_after_s = storage->retry_after_s;
      p.send(res);
      return;
    }
    send_json(res, 200, {{"status", "ready"}});
  });
  server.Get("/metrics", [this](const Request&, Response& res) {
    res.set_content(metrics_.render(gauges_()), "text/plain; version=0.0.4; charset=utf-8");
  });
  server.Get("/v1/service-info", [this](const Request&, Response& res) {
    const MetricGauges g = gauges_();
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
               {"executor", config_.executor},
               {"slurm", config_.executor != "slurm"
                             ? nlohmann::json()
                             : nlohmann::json{{"partition", config_.slurm.partition},
                                              {"account", config_.slurm.account},
                                              {"time_limit", config_.slurm.time_limit},
                                              {"cpus_per_task", config_.threads_per_job},
                                              {"shared_dir", config_.slurm.shared_dir}}},
               {"workers", config_.workers},
               {"threads_per_job", config_.threads_per_job},
               {"worker_nice", config_.worker_nice},
               {"auth", config_.token.empty() ? "none" : "bearer"},
               {"limits",
                {{"max_queue", config_.max_queue},
                 {"max_particles", config_.max_particles},
                 {"max_steps", config_.max_steps},
                 {"max_scene_steps", config_.max_scene_steps},
                 {"max_output_bytes", config_.max_output_bytes},
                 {"max_job_seconds", config_.max_job_seconds},
                 {"max_body_bytes", config_.max_body_bytes},
                 {"max_streams", config_.max_streams},
                 {"http_threads", config_.http_threads},
                 {"header_timeout_s", config_.header_timeout_s},
                 {"max_connections_per_client", config_.max_connections_per_client},
                 {"max_wait_s", config_.max_wait_s},
                 {"heartbeat_s", config_.heartbeat_s},
                 {"retain_days", config_.retain_days},
                 {"max_disk", config_.max_disk}}},
               {"queue", {{"length", g.queue_length}, {"capacity", g.queue_capacity}}},
               {"streams", {{"active", g.streams_active}, {"cap", g.streams_cap}}},
               {"non_finite_numbers",
                "never written: a record holding one fails the job with numerical_instability"}});
  });

  // ---- jobs --------------------------------------------------------------------------------
  server.Post("/v1/jobs",
              [this](const Request& req, Response& res, const httplib::ContentReader& reader) {
                nlohmann::json doc;
                if (!read_json_body(req, res, reader, config_.max_body_bytes, "a scene", doc))
                  return;
                send_result(res, jobs_.submit(doc, req.get_header_value("Idempotency-Key")));
              });
  server.Get("/v1/jobs", [this](const Request& req, Response& res) {
    JobListQuery q;
    if (req.has_param("state")) {
      q.state = parse_job_state(req.get_param_value("state"));
      if (!q.state)
        return invalid_parameter("state",
                                 "one of queued, running, cancelling, succeeded, failed, cancelled")
            .send(res);
    }
    for (std::size_t i = 0; i < req.get_param_value_count("tag"); ++i) {
      const std::string t = req.get_param_value("tag", i);
      const auto colon = t.find(':');
      if (colon == std::string::npos || colon == 0)
        return invalid_parameter("tag", "KEY:VALUE, e.g. tag=sweep:s...").send(res);
      q.tags.emplace_back(t.substr(0, colon), t.substr(colon + 1));
    }
    if (req.has_param("limit")) {
      std::int64_t limit = 0;
      if (!parse_i64(req.get_param_value("limit"), limit) || limit < 1 || limit > 1000)
        return invalid_parameter("limit", "an integer from 1 to 1000").send(res);
      q.limit = static_cast<std::size_t>(limit);
    }
    if (req.has_param("page_token")) {
      q.page_token = req.get_param_value("page_token");
      if (!IdGenerator::valid(q.page_token, 'j'))
        return invalid_parameter("page_token", "not a token this service issued").send(res);
    }
    send_result(res, jobs_.list(q));
  });
  server.Get(R"(/v1/jobs/([^/]+))", [this](const Request& req, Response& res) {
    send_result(res, jobs_.get(req.matches[1]));
  });
  server.Delete(R"(/v1/jobs/([^/]+))", [this](const Request& req, Response& res) {
    send_result(res, jobs_.remove(req.matches[1]));
  });
  server.Post(R"(/v1/jobs/([^/]+)/cancel)",
              [this](const Request& req, Response& res, const httplib::ContentReader& reader) {
                drain_body(req, reader);
                send_result(res, jobs_.cancel(req.matches[1]));
              });
  server.Post(R"(/v1/jobs/([^/]+)/resume)",
              [this](const Request& req, Response& res, const httplib::ContentReader& reader) {
                drain_body(req, reader);
                send_result(res, jobs_.resume(req.matches[1]));
              });
  server.Get(R"(/v1/jobs/([^/]+)/log)", [this](const Request& req, Response& res) {
    auto job = jobs_.find(req.matches[1]);
    if (!job) return JobManager::not_found(req.matches[1]).send(res);
    std::string text;
    DurableFile::read((std::filesystem::path(job->dir) / "log.txt").string(), text);
    res.set_content(text, "text/plain; charset=utf-8");
  });

  server.Get(R"(/v1/jobs/([^/]+)/observables)", [this](const Request& req, Response& res) {
    auto job = jobs_.find(req.matches[1]);
    if (!job) return JobManager::not_found(req.matches[1]).send(res);
    std::int64_t after = 0, limit = 1000;
    double wait = 0;
    if (req.has_param("after") && (!parse_i64(req.get_param_value("after"), after) || after < 0))
      return invalid_parameter("after", "an event seq (integer >= 0)").send(res);
    if (req.has_param("limit") &&
        (!parse_i64(req.get_param_value("limit"), limit) || limit < 1 || limit > 10000))
      return invalid_parameter("limit", "an integer from 1 to 10000").send(res);
    if (req.has_param("wait") && (!parse_seconds(req.get_param_value("wait"), wait) || wait < 0 ||
                                  wait > config_.max_wait_s))
      return invalid_parameter("wait", "seconds from 0 to " +
                                           std::to_string(static_cast<int>(config_.max_wait_s)))
          .send(res);
    const auto lim = static_cast<std::size_t>(limit);
    EventPage page = job->events.observables_after(after, lim);
    if (page.items.empty() && wait > 0 && !is_terminal(job->current_state())) {
      // A long-poll holds a pooled thread like a stream; at the cap it answers at once.
      if (auto ticket = gate_.try_acquire()) {
        const auto deadline = Clock::now() + std::chrono::duration<double>(wait);
        while (page.items.empty() && !stopping_.load() && !is_terminal(job->current_state()) &&
               Clock::now() < deadline) {
          const auto left =
              std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
          job->events.wait_beyond(page.next, std::min(left, std::chrono::milliseconds(250)));
          page = job->events.observables_after(after, lim);
        }
      }
    }
    const JobState state = job->current_state();
    const bool done =
        is_terminal(state) && job->events.observables_after(page.next, 1).items.empty();
    send_json(
        res, 200,
        {{"items", page.items}, {"next", page.next}, {"state", to_string(state)}, {"done", done}});
  });

  server.Get(R"(/v1/jobs/([^/]+)/events)", [this](const Request& req, Response& res) {
    auto job = jobs_.find(req.matches[1]);
    if (!job) return JobManager::not_found(req.matches[1]).send(res);
    std::int64_t after = 0;
    if (req.has_param("after") && (!parse_i64(req.get_param_value("after"), after) || after < 0))
      return invalid_parameter("after", "an event seq (integer >= 0)").send(res);
    if (req.has_header("Last-Event-ID")) {
      std::int64_t last = 0;
      if (!parse_i64(req.get_header_value("Last-Event-ID"), last) || last < 0)
        return invalid_parameter("Last-Event-ID", "an event seq (integer >= 0)").send(res);
      after = std::max(after, last);
    }
    const bool sse = req.get_header_value("Accept").find("text/event-stream") != std::string::npos;
    auto ticket = gate_.try_acquire();
    if (!ticket) {
      metrics_.count_stream_rejected();
      Problem p = Problem::make(
          503, "too-many-streams",
          std::to_string(gate_.cap()) + " streams are open (--max-streams); retry shortly");
      p.limit = std::make_pair(std::string("max_streams"), nlohmann::json(gate_.cap()));
      p.retry_after_s = 2;
      return p.send(res);
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    auto cursor = std::make_shared<std::int64_t>(after);
    auto last_write = std::make_shared<Clock::time_point>(Clock::now());
    auto first = std::make_shared<bool>(true);
    const auto heartbeat = std::chrono::duration<double>(config_.heartbeat_s);
    // text/event-stream and application/x-ndjson are never gzip-compressed by the
    // library, so each event leaves at once.
    res.set_chunked_content_provider(
        sse ? "text/event-stream" : "application/x-ndjson",
        [this, job, ticket, cursor, last_write, first, sse, heartbeat](std::size_t,
                                                                       httplib::DataSink& sink) {
          std::string out;
          if (*first && sse) out = "retry: 2000\n\n";
          *first = false;
          bool ended = false;
          for (const auto& e : job->events.lines_after(*cursor, 256)) {
            out += sse ? sse_frame(e) : e.line + "\n";
            *cursor = e.seq;
            if (e.type == "end") {
              ended = true;
              break;
            }
          }
          if (!out.empty()) {
            if (!sink.write(out.data(), out.size())) return false;
            *last_write = Clock::now();
            if (ended) sink.done();
            return true;
          }
          // A cursor at or past the end of a finished job: nothing more will come.
          if (job->events.has_end() && *cursor >= job->events.last_seq()) {
            sink.done();
            return true;
          }
          // Block (never spin) until an event, a heartbeat, or the shutdown.
          while (!stopping_.load()) {
            if (job->events.wait_beyond(*cursor, std::chrono::milliseconds(200))) return true;
            if (Clock::now() - *last_write >= heartbeat) {
              const std::string beat = sse ? ": heartbeat\n\n" : "\n";
              if (!sink.write(beat.data(), beat.size())) return false;
              *last_write = Clock::now();
              return true;
            }
          }
          sink.done();
          return true;
        });
  });

  server.Get(R"(/v1/jobs/([^/]+)/trajectory)", [this](const Request& req, Response& res) {
    auto job = jobs_.find(req.matches[1]);
    if (!job) return JobManager::not_found(req.matches[1]).send(res);
    const JobState state = job->current_state();
    if (!is_terminal(state))
      return send_problem(res, 409, "job-not-finished",
                          std::string("job is ") + to_string(state) +
                              "; the trajectory is served once it has finished");
    const std::string path = (std::filesystem::path(job->dir) / "trajectory.h5").string();
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return send_problem(res, 404, "no-trajectory", "this job wrote no trajectory");
    auto file = std::make_shared<std::ifstream>(path, std::ios::binary);
    if (!*file) return send_problem(res, 404, "no-trajectory", "the trajectory cannot be read");
    res.set_header("Content-Disposition", "attachment; filename=\"" + job->id + ".h5\"");
    res.set_content_provider(
        static_cast<std::size_t>(size), "application/x-hdf5",
        [file](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
          std::vector<char> buf(std::min<std::size_t>(length, 1 << 16));
          file->clear();
          file->seekg(static_cast<std::streamoff>(offset));
          file->read(buf.data(), static_cast<std::streamsize>(buf.size()));
          const auto n = file->gcount();
          if (n <= 0) return false;
          return sink.write(buf.data(), static_cast<std::size_t>(n));
        });
  });

  server.Get(R"(/v1/jobs/([^/]+)/analysis)", [this](const Request& req, Response& res) {
    auto job = jobs_.find(req.matches[1]);
    if (!job) return JobManager::not_found(req.matches[1]).send(res);
    nlohmann::json summary;
    std::shared_ptr<analysis::RunAnalysis> live;
    JobState state;
    {
      std::lock_guard lock(job->mutex);
      summary = job->summary_locked();
      live = job->analysis;
      state = job->state;
    }
    bool partial = false;
    // The run diagnostics belong to the job (GET /v1/jobs/{id}), not to the analysis; a job
    // that never sheared has a summary of diagnostics only: nothing to analyse.
    if (summary.is_object()) {
      summary.erase("diagnostics");
      summary.erase("warnings");
      if (!summary.contains("critical_state")) summary = nullptr;
    }
    if (summary.is_null() && live && live->sheared_strain() > 0) {
      summary = analysis::to_json(live->finish());
      partial = true;
    }
    std::string text;  // a job running on another node (Slurm) writes its partial analysis
    if (summary.is_null() && !is_terminal(state) &&
        DurableFile::read(NodeRunFiles::partial_analysis_path(job->dir), text)) {
      summary = nlohmann::json::parse(text, nullptr, false);
      partial = !summary.is_discarded();
      if (summary.is_discarded()) summary = nullptr;
    }
    if (summary.is_null())
      return send_problem(
          res, 409, "analysis-unavailable",
          std::string("job is ") + to_string(state) + " and has no sheared strain to analyse yet");
    if (summary.is_object()) {
      summary["job_id"] = job->id;
      summary["state"] = to_string(state);
      summary["partial"] = partial;
    }
    send_json(res, 200, summary);
  });

  install_frame_routes(server, jobs_);
  install_dashboard_routes(server, config_.web_dir);

  // ---- sweeps ------------------------------------------------------------------------------
  server.Post("/v1/sweeps",
              [this](const Request& req, Response& res, const httplib::ContentReader& reader) {
                nlohmann::json doc;
                if (!read_json_body(req, res, reader, config_.max_body_bytes,
                                    "a sweep {scene, parameter, values}", doc))
                  return;
                send_result(res, sweeps_.create(doc));
              });
  server.Get(R"(/v1/sweeps/([^/]+))", [this](const Request& req, Response& res) {
    send_result(res, sweeps_.get(req.matches[1]));
  });
  server.Post(R"(/v1/sweeps/([^/]+)/cancel)",
              [this](const Request& req, Response& res, const httplib::ContentReader& reader) {
                drain_body(req, reader);
                send_result(res, sweeps_.cancel(req.matches[1]));
              });
}

}  // namespace shearcell::server

// The job's live streams: GET /v1/jobs/{id}/events (Server-Sent Events, or NDJSON) and
// the observables' long-poll. Each holds a pooled thread, so both pass the StreamGate.
#include <httplib.h>

#include <algorithm>
#include <memory>

#include "http_helpers.h"
#include "routes.h"

namespace shearcell::server {
namespace {

using httplib::Request;
using httplib::Response;
using Clock = std::chrono::steady_clock;

std::string sse_frame(const EventLine& e) {
  return "id: " + std::to_string(e.seq) + "\nevent: " + e.type + "\ndata: " + e.line + "\n\n";
}

}  // namespace

void install_stream_routes(httplib::Server& server, const RouteContext& ctx) {
  server.Get(R"(/v1/jobs/([^/]+)/observables)", [&ctx](const Request& req, Response& res) {
    auto found = ctx.jobs.lookup(req.matches[1]);
    if (!found.ok()) return send_error(res, found.error());
    std::shared_ptr<Job> job = found.value();
    std::int64_t after = 0, limit = 1000;
    double wait = 0;
    if (req.has_param("after") && (!parse_i64(req.get_param_value("after"), after) || after < 0))
      return invalid_parameter("after", "an event seq (integer >= 0)").send(res);
    if (req.has_param("limit") &&
        (!parse_i64(req.get_param_value("limit"), limit) || limit < 1 || limit > 10000))
      return invalid_parameter("limit", "an integer from 1 to 10000").send(res);
    if (req.has_param("wait") && (!parse_seconds(req.get_param_value("wait"), wait) || wait < 0 ||
                                  wait > ctx.config.max_wait_s))
      return invalid_parameter("wait", "seconds from 0 to " +
                                           std::to_string(static_cast<int>(ctx.config.max_wait_s)))
          .send(res);
    const auto lim = static_cast<std::size_t>(limit);
    EventPage page = job->events.observables_after(after, lim);
    if (page.items.empty() && wait > 0 && !is_terminal(job->current_state())) {
      // A long-poll holds a pooled thread like a stream; at the cap it answers at once.
      if (auto ticket = ctx.gate.try_acquire()) {
        const auto deadline = Clock::now() + std::chrono::duration<double>(wait);
        while (page.items.empty() && !ctx.stopping.load() && !is_terminal(job->current_state()) &&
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

  server.Get(R"(/v1/jobs/([^/]+)/events)", [&ctx](const Request& req, Response& res) {
    auto found = ctx.jobs.lookup(req.matches[1]);
    if (!found.ok()) return send_error(res, found.error());
    std::shared_ptr<Job> job = found.value();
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
    auto ticket = ctx.gate.try_acquire();
    if (!ticket) {
      ctx.metrics.count_stream_rejected();
      Problem p = Problem::make(
          503, "too-many-streams",
          std::to_string(ctx.gate.cap()) + " streams are open (--max-streams); retry shortly");
      p.limit = std::make_pair(std::string("max_streams"), nlohmann::json(ctx.gate.cap()));
      p.retry_after_s = 2;
      return p.send(res);
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    auto cursor = std::make_shared<std::int64_t>(after);
    auto last_write = std::make_shared<Clock::time_point>(Clock::now());
    auto first = std::make_shared<bool>(true);
    const auto heartbeat = std::chrono::duration<double>(ctx.config.heartbeat_s);
    // text/event-stream and application/x-ndjson are never gzip-compressed by the
    // library, so each event leaves at once.
    res.set_chunked_content_provider(
        sse ? "text/event-stream" : "application/x-ndjson",
        [&ctx, job, ticket, cursor, last_write, first, sse, heartbeat](std::size_t,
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
          while (!ctx.stopping.load()) {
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
}

}  // namespace shearcell::server

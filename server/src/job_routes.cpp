// The job resource: submit, list, get, delete, cancel, resume, and what a job wrote (its
// log, trajectory and analysis). Requests are parsed here; the JobManager does the work.
#include <httplib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "http_helpers.h"
#include "routes.h"
#include "shearcell/analysis/run_analysis.h"
#include "shearcell/server/durable_file.h"
#include "shearcell/server/id_generator.h"
#include "shearcell/server/node_run_files.h"

namespace shearcell::server {
namespace {

using httplib::Request;
using httplib::Response;

// POST /v1/jobs takes a bare scene or {scene, tags}. Sends the problem and returns false
// when the body or the Idempotency-Key is wrong.
bool parse_job_request(const Request& req, const nlohmann::json& body, Response& res,
                       JobRequest& out) {
  out.scene = body;
  if (body.is_object() && body.contains("scene")) {
    out.scene_pointer = "/scene";
    out.scene = body["scene"];
    ServiceError error =
        ServiceError::make(ErrorKind::invalid_request, "the job request is invalid");
    for (const auto& [k, v] : body.items()) {
      if (k == "scene") continue;
      if (k == "tags")
        parse_tags(v, out.tags, error.errors);
      else
        error.errors.push_back({"/" + k, "unknown field; expected scene and tags"});
    }
    if (!error.errors.empty()) {
      send_error(res, error);
      return false;
    }
  }
  IdempotencyKey key;
  if (!read_idempotency_key(req, res, body, key)) return false;
  out.idempotency_key = std::move(key.key);
  out.body_hash = std::move(key.body_hash);
  return true;
}

// Sends a problem and returns false when a query value is wrong.
bool parse_list_query(const Request& req, Response& res, JobListQuery& q) {
  if (req.has_param("state")) {
    q.state = parse_job_state(req.get_param_value("state"));
    if (!q.state) {
      invalid_parameter("state", "one of queued, running, cancelling, succeeded, failed, cancelled")
          .send(res);
      return false;
    }
  }
  for (std::size_t i = 0; i < req.get_param_value_count("tag"); ++i) {
    const std::string t = req.get_param_value("tag", i);
    const auto colon = t.find(':');
    if (colon == std::string::npos || colon == 0) {
      invalid_parameter("tag", "KEY:VALUE, e.g. tag=sweep:s...").send(res);
      return false;
    }
    q.tags.emplace_back(t.substr(0, colon), t.substr(colon + 1));
  }
  if (req.has_param("limit")) {
    std::int64_t limit = 0;
    if (!parse_i64(req.get_param_value("limit"), limit) || limit < 1 || limit > 1000) {
      invalid_parameter("limit", "an integer from 1 to 1000").send(res);
      return false;
    }
    q.limit = static_cast<std::size_t>(limit);
  }
  if (req.has_param("page_token")) {
    q.page_token = req.get_param_value("page_token");
    if (!IdGenerator::valid(q.page_token, 'j')) {
      invalid_parameter("page_token", "not a token this service issued").send(res);
      return false;
    }
  }
  return true;
}

void send_trajectory(const Job& job, Response& res) {
  const JobState state = job.current_state();
  if (!is_terminal(state))
    return send_problem(res, 409, "job-not-finished",
                        std::string("job is ") + to_string(state) +
                            "; the trajectory is served once it has finished");
  const std::string path = (std::filesystem::path(job.dir) / "trajectory.h5").string();
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return send_problem(res, 404, "no-trajectory", "this job wrote no trajectory");
  auto file = std::make_shared<std::ifstream>(path, std::ios::binary);
  if (!*file) return send_problem(res, 404, "no-trajectory", "the trajectory cannot be read");
  res.set_header("Content-Disposition", "attachment; filename=\"" + job.id + ".h5\"");
  res.set_content_provider(static_cast<std::size_t>(size), "application/x-hdf5",
                           [file](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             std::vector<char> buf(std::min<std::size_t>(length, 1 << 16));
                             file->clear();
                             file->seekg(static_cast<std::streamoff>(offset));
                             file->read(buf.data(), static_cast<std::streamsize>(buf.size()));
                             const auto n = file->gcount();
                             if (n <= 0) return false;
                             return sink.write(buf.data(), static_cast<std::size_t>(n));
                           });
}

void send_analysis(Job& job, Response& res) {
  nlohmann::json summary;
  std::shared_ptr<analysis::RunAnalysis> live;
  JobState state;
  {
    std::lock_guard lock(job.mutex);
    summary = job.summary_locked();
    live = job.analysis;
    state = job.state;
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
      DurableFile::read(NodeRunFiles::partial_analysis_path(job.dir), text)) {
    summary = nlohmann::json::parse(text, nullptr, false);
    partial = !summary.is_discarded();
    if (summary.is_discarded()) summary = nullptr;
  }
  if (summary.is_null())
    return send_problem(
        res, 409, "analysis-unavailable",
        std::string("job is ") + to_string(state) + " and has no sheared strain to analyse yet");
  if (summary.is_object()) {
    summary["job_id"] = job.id;
    summary["state"] = to_string(state);
    summary["partial"] = partial;
  }
  send_json(res, 200, summary);
}

}  // namespace

void install_job_routes(httplib::Server& server, const RouteContext& ctx) {
  server.Post("/v1/jobs",
              [&ctx](const Request& req, Response& res, const httplib::ContentReader& reader) {
                nlohmann::json doc;
                if (!read_json_body(req, res, reader, ctx.config.max_body_bytes, "a scene", doc))
                  return;
                JobRequest request;
                if (!parse_job_request(req, doc, res, request)) return;
                auto submitted = ctx.jobs.submit(std::move(request));
                if (!submitted.ok()) return send_error(res, submitted.error());
                const Submission& s = submitted.value();
                res.set_header("Location", "/v1/jobs/" + s.job->id);
                send_json(res, s.replayed ? 200 : 201, s.job->to_json(true));
              });
  server.Get("/v1/jobs", [&ctx](const Request& req, Response& res) {
    JobListQuery q;
    if (!parse_list_query(req, res, q)) return;
    const JobPage page = ctx.jobs.list(q);
    nlohmann::json items = nlohmann::json::array();
    for (const auto& job : page.jobs) items.push_back(job->to_json(false));
    send_json(res, 200,
              {{"jobs", items},
               {"next_page_token",
                page.next_page_token ? nlohmann::json(*page.next_page_token) : nlohmann::json()}});
  });
  server.Get(R"(/v1/jobs/([^/]+))", [&ctx](const Request& req, Response& res) {
    auto job = ctx.jobs.lookup(req.matches[1]);
    if (!job.ok()) return send_error(res, job.error());
    send_json(res, 200, job.value()->to_json(true));
  });
  server.Delete(R"(/v1/jobs/([^/]+))", [&ctx](const Request& req, Response& res) {
    if (auto error = ctx.jobs.remove(req.matches[1])) return send_error(res, *error);
    res.status = 204;
  });
  server.Post(R"(/v1/jobs/([^/]+)/cancel)",
              [&ctx](const Request& req, Response& res, const httplib::ContentReader& reader) {
                drain_body(req, reader);
                auto cancelled = ctx.jobs.cancel(req.matches[1]);
                if (!cancelled.ok()) return send_error(res, cancelled.error());
                const Cancellation& c = cancelled.value();
                send_json(res, c.already_cancelled ? 200 : 202, c.job->to_json(false));
              });
  server.Post(R"(/v1/jobs/([^/]+)/resume)",
              [&ctx](const Request& req, Response& res, const httplib::ContentReader& reader) {
                drain_body(req, reader);
                auto resumed = ctx.jobs.resume(req.matches[1]);
                if (!resumed.ok()) return send_error(res, resumed.error());
                res.set_header("Location", "/v1/jobs/" + resumed.value()->id);
                send_json(res, 202, resumed.value()->to_json(false));
              });
  server.Get(R"(/v1/jobs/([^/]+)/log)", [&ctx](const Request& req, Response& res) {
    auto job = ctx.jobs.lookup(req.matches[1]);
    if (!job.ok()) return send_error(res, job.error());
    std::string text;
    DurableFile::read((std::filesystem::path(job.value()->dir) / "log.txt").string(), text);
    res.set_content(text, "text/plain; charset=utf-8");
  });
  server.Get(R"(/v1/jobs/([^/]+)/trajectory)", [&ctx](const Request& req, Response& res) {
    auto job = ctx.jobs.lookup(req.matches[1]);
    if (!job.ok()) return send_error(res, job.error());
    send_trajectory(*job.value(), res);
  });
  server.Get(R"(/v1/jobs/([^/]+)/analysis)", [&ctx](const Request& req, Response& res) {
    auto job = ctx.jobs.lookup(req.matches[1]);
    if (!job.ok()) return send_error(res, job.error());
    send_analysis(*job.value(), res);
  });
}

}  // namespace shearcell::server

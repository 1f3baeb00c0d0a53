#include "shearcell/server/problem.h"

#include <httplib.h>

#include <map>

namespace shearcell::server {

std::string problem_title(const std::string& slug) {
  static const std::map<std::string, std::string> titles{
      {"malformed-json", "The request body is not well-formed JSON"},
      {"unsupported-media-type", "The request body is not JSON"},
      {"body-too-large", "The request body exceeds the size limit"},
      {"invalid-scene", "The scene is invalid"},
      {"invalid-request", "The request is invalid"},
      {"invalid-parameter", "A query parameter is invalid"},
      {"limit-exceeded", "A service limit is exceeded"},
      {"queue-full", "The job queue is full"},
      {"too-many-streams", "Too many concurrent streams"},
      {"job-not-found", "No such job"},
      {"sweep-not-found", "No such sweep"},
      {"not-found", "No such resource"},
      {"method-not-allowed", "Method not allowed"},
      {"job-finished", "The job has already finished"},
      {"job-not-finished", "The job has not finished"},
      {"job-running", "The job is still running"},
      {"job-not-resumable", "Only a failed or cancelled job can be resumed"},
      {"no-trajectory", "The job has no trajectory"},
      {"analysis-unavailable", "No sheared strain to analyse yet"},
      {"frame-not-found", "No such stored frame"},
      {"dashboard-not-built", "The dashboard was not built"},
      {"idempotency-key-reused", "The Idempotency-Key was used with another body"},
      {"unauthorized", "Missing or wrong bearer token"},
      {"shutting-down", "The service is shutting down"},
      {"insufficient-storage", "The data directory's disk is full"},
      {"storage-unavailable", "The job store cannot be written"},
      {"read-only", "The service is in read-only degraded mode"},
      {"too-many-connections", "Too many connections from one address"},
      {"request-timeout", "The request did not arrive in time"},
      {"internal", "Internal error"},
      {"bad-request", "Bad request"},
  };
  auto it = titles.find(slug);
  return it == titles.end() ? "Error" : it->second;
}

nlohmann::json Problem::to_json() const {
  nlohmann::json j = {{"type", "/v1/problems/" + slug},
                      {"title", title.empty() ? problem_title(slug) : title},
                      {"status", status},
                      {"detail", detail}};
  if (!errors.empty()) {
    auto& arr = j["errors"] = nlohmann::json::array();
    for (const auto& e : errors) arr.push_back({{"pointer", e.pointer}, {"detail", e.detail}});
  }
  if (limit) j["limit"] = {{"name", limit->first}, {"value", limit->second}};
  return j;
}

void Problem::send(httplib::Response& res) const {
  res.status = status;
  if (retry_after_s) res.set_header("Retry-After", std::to_string(*retry_after_s));
  if (status == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"shearcell\"");
  res.set_content(to_json().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                  "application/problem+json");
}

Problem Problem::make(int status, std::string slug, std::string detail) {
  Problem p;
  p.status = status;
  p.title = problem_title(slug);
  p.slug = std::move(slug);
  p.detail = std::move(detail);
  return p;
}

Problem Problem::for_status(int status) {
  switch (status) {
    case 400:
      return make(400, "bad-request", "the request could not be read");
    case 401:
      return make(401, "unauthorized", "send Authorization: Bearer <token>");
    case 404:
      return make(404, "not-found", "no such route; see /v1/service-info and api/openapi.yaml");
    case 405:
      return make(405, "method-not-allowed", "this route does not take that method");
    case 413:
      return make(413, "body-too-large", "the request body exceeds the size limit");
    case 415:
      return make(415, "unsupported-media-type", "send application/json");
    default:
      break;
  }
  if (status >= 500) return make(status, "internal", "the service failed to answer");
  return make(status, "bad-request", "the request was not accepted");
}

ProblemType problem_type(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::job_not_found:
      return {404, "job-not-found", std::nullopt};
    case ErrorKind::sweep_not_found:
      return {404, "sweep-not-found", std::nullopt};
    case ErrorKind::invalid_scene:
      return {422, "invalid-scene", std::nullopt};
    case ErrorKind::invalid_request:
      return {422, "invalid-request", std::nullopt};
    case ErrorKind::limit_exceeded:
      return {422, "limit-exceeded", std::nullopt};
    case ErrorKind::idempotency_key_reused:
      return {422, "idempotency-key-reused", std::nullopt};
    case ErrorKind::job_finished:
      return {409, "job-finished", std::nullopt};
    case ErrorKind::job_running:
      return {409, "job-running", std::nullopt};
    case ErrorKind::job_not_resumable:
      return {409, "job-not-resumable", std::nullopt};
    case ErrorKind::queue_full:
      return {503, "queue-full", 5};
    case ErrorKind::shutting_down:
      return {503, "shutting-down", 5};
    case ErrorKind::read_only:
      return {503, "read-only", 60};
    case ErrorKind::disk_full:
      return {507, "insufficient-storage", 60};
    case ErrorKind::store_busy:
      return {503, "storage-unavailable", 5};
    case ErrorKind::store_unwritable:
      return {503, "storage-unavailable", 60};
  }
  return {};
}

Problem to_problem(const ServiceError& error) {
  const ProblemType type = problem_type(error.kind);
  Problem p = type.status == 0 ? Problem::make(500, "internal", error.detail)
                               : Problem::make(type.status, type.slug, error.detail);
  p.errors = error.errors;
  p.limit = error.limit;
  p.retry_after_s = type.retry_after_s;
  return p;
}

}  // namespace shearcell::server

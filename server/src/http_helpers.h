// What the route files share: answering JSON and problem+json, turning domain errors into
// problems, reading request bodies and query values, the bearer check and request tags.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/server/problem.h"
#include "shearcell/server/service_error.h"

namespace httplib {
struct Request;
struct Response;
class ContentReader;
}  // namespace httplib

namespace shearcell::server {

void send_json(httplib::Response& res, int status, const nlohmann::json& body);
void send_problem(httplib::Response& res, int status, const std::string& slug,
                  const std::string& detail);
/// The problem a domain error maps to (problem_type in problem.cpp), sent.
void send_error(httplib::Response& res, const ServiceError& error);

std::string lower(std::string s);

/// A POST without Content-Length (curl -X POST) is a valid empty body; the library would
/// refuse it with 400 or, through a content reader, wait for EOF.
bool has_body(const httplib::Request& req);
/// Reads and drops a body the route does not use, so the keep-alive stream stays in step.
void drain_body(const httplib::Request& req, const httplib::ContentReader& reader);
/// Reads the body itself (content reader) so that a form content type is not parsed as a
/// form by the library (which refuses such bodies beyond 8 KiB), then parses JSON. On
/// failure the problem is sent and false returned. `what` names the expected document in
/// the messages ("a scene", "a sweep").
bool read_json_body(const httplib::Request& req, httplib::Response& res,
                    const httplib::ContentReader& reader, std::size_t max_bytes,
                    const std::string& what, nlohmann::json& doc);

/// The whole text as an integer / a finite number, or false.
bool parse_i64(const std::string& text, std::int64_t& out);
bool parse_seconds(const std::string& text, double& out);
/// 400 invalid-parameter naming the query parameter (or header) and what it must be.
Problem invalid_parameter(const std::string& name, const std::string& detail);

/// 401 unless the request carries `Authorization: Bearer <token>` (compared in constant time).
std::optional<Problem> authorization_problem(const httplib::Request& req, const std::string& token);

/// Checks a request's `tags` (at most 32; names 1-64 of [A-Za-z0-9_.-], so that
/// `?tag=KEY:VALUE` can name them; string values up to 256 characters) into `out`;
/// errors point at /tags/...
void parse_tags(const nlohmann::json& tags, std::map<std::string, std::string>& out,
                std::vector<FieldError>& errors);

/// A creating request's `Idempotency-Key` header and what identifies the body it came
/// with: the same key with the same body is a retry (the original answered again), with
/// another body a mistake (422). No header: an empty key.
struct IdempotencyKey {
  std::string key;
  std::string body_hash;  ///< of the parsed body, stored with what the request created
};
/// Sends 400 invalid-request and returns false when the header is not 1-255 printable
/// characters.
bool read_idempotency_key(const httplib::Request& req, httplib::Response& res,
                          const nlohmann::json& body, IdempotencyKey& out);

}  // namespace shearcell::server

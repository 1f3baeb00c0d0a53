// RFC 9457 problem details: every error the service answers, as one value type.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/server/service_error.h"

namespace httplib {
struct Response;
}

namespace shearcell::server {

struct Problem {
  int status = 500;
  std::string slug;  ///< type is "/v1/problems/<slug>" (each documented in api/openapi.yaml)
  std::string title;
  std::string detail;
  std::vector<FieldError> errors;
  std::optional<std::pair<std::string, nlohmann::json>> limit;  ///< {name, value}
  std::optional<int> retry_after_s;

  nlohmann::json to_json() const;
  /// Writes the body, the content type and Retry-After onto the response.
  void send(httplib::Response& res) const;

  static Problem make(int status, std::string slug, std::string detail);
  /// The default problem for a bare status (unrouted paths, library-level errors).
  static Problem for_status(int status);
};

/// How a domain error is answered: its status, problem type and Retry-After.
struct ProblemType {
  int status = 0;  ///< 0: the kind has no mapping (a test walks every kind)
  const char* slug = "";
  std::optional<int> retry_after_s;
};
ProblemType problem_type(ErrorKind kind);

/// The problem+json answer to a domain error: the one place errors become HTTP.
Problem to_problem(const ServiceError& error);

/// The title every slug carries (the same table documents the OpenAPI problem types).
std::string problem_title(const std::string& slug);

}  // namespace shearcell::server

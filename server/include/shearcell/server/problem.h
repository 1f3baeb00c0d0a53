// RFC 9457 problem details: every error the service answers, as one value type.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace httplib {
struct Response;
}

namespace shearcell::server {

struct ProblemFieldError {
  std::string pointer;  ///< RFC 6901 pointer into the request body
  std::string detail;
};

struct Problem {
  int status = 500;
  std::string slug;  ///< type is "/v1/problems/<slug>" (each documented in api/openapi.yaml)
  std::string title;
  std::string detail;
  std::vector<ProblemFieldError> errors;
  std::optional<std::pair<std::string, nlohmann::json>> limit;  ///< {name, value}
  std::optional<int> retry_after_s;

  nlohmann::json to_json() const;
  /// Writes the body, the content type and Retry-After onto the response.
  void send(httplib::Response& res) const;

  static Problem make(int status, std::string slug, std::string detail);
  /// The default problem for a bare status (unrouted paths, library-level errors).
  static Problem for_status(int status);
};

/// The answer to a store write that failed with the OS error `os_error`: 507
/// insufficient-storage for a full disk, 503 storage-unavailable (with Retry-After) for
/// exhausted descriptors or an unwritable directory. `what` says what failed.
Problem storage_problem(int os_error, const std::string& what);

/// The title every slug carries (the same table documents the OpenAPI problem types).
std::string problem_title(const std::string& slug);

}  // namespace shearcell::server

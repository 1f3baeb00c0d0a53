// What the service's managers answer when an operation cannot be done: a domain error
// (what went wrong, where in the request, which limit), never an HTTP status. The HTTP
// layer turns each kind into its status and problem type in one table (problem.cpp).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace shearcell::server {

enum class ErrorKind {
  job_not_found,
  sweep_not_found,
  invalid_scene,           ///< the scene breaks a rule; `errors` point into it
  invalid_request,         ///< the request around the scene (tags, sweep fields) is wrong
  limit_exceeded,          ///< a service limit (--max-*); `limit` names it
  idempotency_key_reused,  ///< the key was used for another body
  job_finished,            ///< cancel of a job that succeeded or failed
  job_running,             ///< delete of a job that has not finished
  job_not_resumable,       ///< resume of a job that succeeded or is not finished
  queue_full,
  shutting_down,
  read_only,                ///< the store could not be written at start: nothing changes
  disk_full,                ///< a store write found no space
  store_busy,               ///< a store write ran out of descriptors or memory: retry shortly
  store_unwritable,         ///< a store write failed otherwise: the operator must fix it
  last = store_unwritable,  ///< keep on the last kind: tests walk every kind up to it
};

/// The kind's name, for logs and tests ("job_not_found").
const char* to_string(ErrorKind kind);

struct FieldError {
  std::string pointer;  ///< RFC 6901 pointer into the request body
  std::string detail;
};

struct ServiceError {
  ErrorKind kind = ErrorKind::invalid_request;
  std::string detail;  ///< one sentence: what, and what to do
  std::vector<FieldError> errors;
  std::optional<std::pair<std::string, nlohmann::json>> limit;  ///< {name, value}

  static ServiceError make(ErrorKind kind, std::string detail);
  /// `kind` for an id that names nothing: "'x' is not a <noun> id (<prefix> + 20 hex
  /// digits)" when malformed, else "no <noun> <id>".
  static ServiceError not_found(ErrorKind kind, char prefix, const std::string& noun,
                                const std::string& id);
  /// A limit error naming the limit and the place in the request that exceeds it.
  static ServiceError limit_error(const std::string& name, nlohmann::json value,
                                  const std::string& pointer, const std::string& detail);
};

/// A store write that failed with the OS error `os_error`: disk_full for ENOSPC/EDQUOT,
/// store_busy for exhausted descriptors or memory, store_unwritable otherwise. `what` says
/// what failed.
ServiceError store_error(int os_error, const std::string& what);

/// A value or the error that prevented it.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit
  Result(ServiceError error)                                             // NOLINT: implicit
      : state_(std::in_place_index<1>, std::move(error)) {}
  bool ok() const { return state_.index() == 0; }
  T& value() { return std::get<0>(state_); }
  const T& value() const { return std::get<0>(state_); }
  const ServiceError& error() const { return std::get<1>(state_); }

 private:
  std::variant<T, ServiceError> state_;
};

}  // namespace shearcell::server

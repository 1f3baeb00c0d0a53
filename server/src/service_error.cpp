#include "shearcell/server/service_error.h"

#include <cerrno>
#include <cstring>

#include "shearcell/server/id_generator.h"

namespace shearcell::server {

const char* to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::job_not_found:
      return "job_not_found";
    case ErrorKind::sweep_not_found:
      return "sweep_not_found";
    case ErrorKind::invalid_scene:
      return "invalid_scene";
    case ErrorKind::invalid_request:
      return "invalid_request";
    case ErrorKind::limit_exceeded:
      return "limit_exceeded";
    case ErrorKind::idempotency_key_reused:
      return "idempotency_key_reused";
    case ErrorKind::job_finished:
      return "job_finished";
    case ErrorKind::job_running:
      return "job_running";
    case ErrorKind::job_not_resumable:
      return "job_not_resumable";
    case ErrorKind::queue_full:
      return "queue_full";
    case ErrorKind::shutting_down:
      return "shutting_down";
    case ErrorKind::read_only:
      return "read_only";
    case ErrorKind::disk_full:
      return "disk_full";
    case ErrorKind::store_busy:
      return "store_busy";
    case ErrorKind::store_unwritable:
      return "store_unwritable";
  }
  return "unknown";
}

ServiceError ServiceError::make(ErrorKind kind, std::string detail) {
  ServiceError e;
  e.kind = kind;
  e.detail = std::move(detail);
  return e;
}

ServiceError ServiceError::not_found(ErrorKind kind, char prefix, const std::string& noun,
                                     const std::string& id) {
  if (!IdGenerator::valid(id, prefix)) {
    // Through a local: GCC 12 sees a false -Wrestrict in "'" + id.substr(...) here.
    const std::string shown = id.substr(0, 64);
    return make(kind, "'" + shown + "' is not a " + noun + " id (" + std::string(1, prefix) +
                          " + 20 hex digits)");
  }
  return make(kind, "no " + noun + " " + id);
}

ServiceError ServiceError::limit_error(const std::string& name, nlohmann::json value,
                                       const std::string& pointer, const std::string& detail) {
  ServiceError e = make(ErrorKind::limit_exceeded, detail);
  e.limit = std::make_pair(name, std::move(value));
  e.errors.push_back({pointer, detail});
  return e;
}

ServiceError store_error(int os_error, const std::string& what) {
  if (os_error == ENOSPC || os_error == EDQUOT)
    return ServiceError::make(ErrorKind::disk_full,
                              what + ": the data directory's disk is full (" +
                                  std::strerror(os_error) +
                                  "); nothing was stored. Delete finished jobs "
                                  "(DELETE /v1/jobs/{id}) or free space, then retry");
  if (os_error == EMFILE || os_error == ENFILE || os_error == ENOMEM)
    return ServiceError::make(
        ErrorKind::store_busy,
        what + ": " + std::strerror(os_error) +
            "; nothing was stored. The service is short of file descriptors or memory; retry "
            "shortly");
  return ServiceError::make(ErrorKind::store_unwritable,
                            what + ": " + std::strerror(os_error) +
                                "; nothing was stored. The data directory cannot be written; "
                                "the operator must fix it");
}

}  // namespace shearcell::server

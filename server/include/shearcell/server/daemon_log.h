// The daemon's own log: one JSON line per event on stderr, filtered by --log-level.
#pragma once

#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace shearcell::server {

enum class LogLevel { debug = 0, info = 1, warn = 2, error = 3 };

class DaemonLog {
 public:
  static void set_level(const std::string& level);
  static bool enabled(LogLevel level);
  /// Writes {"time", "level", "event", ...fields} as one line (fields must be an object).
  static void write(LogLevel level, const std::string& event, nlohmann::json fields = {});
};

/// RFC 3339 UTC timestamp with milliseconds, used by every JSON document of the service.
std::string rfc3339_now();

}  // namespace shearcell::server

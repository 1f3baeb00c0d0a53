#include "shearcell/server/daemon_log.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>

namespace shearcell::server {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::info)};
std::mutex g_write_mutex;

const char* level_name(LogLevel l) {
  switch (l) {
    case LogLevel::debug:
      return "debug";
    case LogLevel::info:
      return "info";
    case LogLevel::warn:
      return "warn";
    case LogLevel::error:
      return "error";
  }
  return "info";
}
}  // namespace

std::string rfc3339_now() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  const std::time_t t = system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

void DaemonLog::set_level(const std::string& level) {
  LogLevel l = LogLevel::info;
  if (level == "debug") l = LogLevel::debug;
  if (level == "warn") l = LogLevel::warn;
  if (level == "error") l = LogLevel::error;
  g_level.store(static_cast<int>(l));
}

bool DaemonLog::enabled(LogLevel level) {
  return static_cast<int>(level) >= g_level.load();
}

void DaemonLog::write(LogLevel level, const std::string& event, nlohmann::json fields) {
  if (!enabled(level)) return;
  nlohmann::json line = {{"time", rfc3339_now()}, {"level", level_name(level)}, {"event", event}};
  if (fields.is_object()) {
    for (auto& [k, v] : fields.items()) line[k] = v;
  }
  const std::string text =
      line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  std::lock_guard lock(g_write_mutex);
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
}

}  // namespace shearcell::server

// One job's event log: every state change, progress sample, observable record and log
// line, numbered by a per-job seq (1, 2, ...). The long-poll, SSE and NDJSON views all
// read this one sequence; the file events.ndjson is its append-only durable copy.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "shearcell/server/durable_file.h"

namespace shearcell::server {

struct Event {
  std::int64_t seq = 0;
  std::string type;  ///< state, progress, observables, log, end
  std::string time;  ///< RFC 3339
  nlohmann::json data;
  std::string line;  ///< the compact JSON text of the whole event (no newline)
};

/// What a stream writes: the event's text, without copying its JSON tree.
struct EventLine {
  std::int64_t seq = 0;
  std::string type;
  std::string line;
};

struct EventPage {
  std::vector<nlohmann::json> items;
  std::int64_t next = 0;  ///< cursor to pass as `after` next time
};

class EventLog {
 public:
  /// Reads the existing file (a torn last line from a crash is dropped) and opens it
  /// for appending.
  void open(const std::string& path);
  /// Appends and wakes every waiter; returns the new seq. sync: fdatasync the file.
  std::int64_t append(const std::string& type, nlohmann::json data, bool sync = false);
  /// Events with seq > after, at most limit (0 = all), as their JSON text (streams copy
  /// no JSON trees).
  std::vector<EventLine> lines_after(std::int64_t after, std::size_t limit) const;
  /// Observable records with seq > after, at most limit.
  EventPage observables_after(std::int64_t after, std::size_t limit) const;
  /// Blocks until an event with seq > after exists, the timeout passes, or wake_all().
  /// Returns true when there is something beyond `after`.
  bool wait_beyond(std::int64_t after, std::chrono::milliseconds timeout) const;
  void wake_all() const;
  std::int64_t last_seq() const;
  std::int64_t count(const std::string& type) const;
  bool has_end() const;
  void close();

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::vector<Event> events_;
  AppendFile file_;
};

}  // namespace shearcell::server

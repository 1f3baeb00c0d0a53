// One job's event log: every state change, progress sample, observable record and log
// line, numbered by a per-job seq (1, 2, ...). The long-poll, SSE and NDJSON views all
// read this one sequence; the file events.ndjson is its append-only durable copy.
// No file stays open: each append opens, writes and closes. A running job's events are
// cached in memory for its streams; release() drops the cache once the job has finished
// (its readers then parse the file on demand), so a finished job costs a few counters.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "shearcell/server/durable_file.h"

namespace shearcell::server {

// clang-tidy 14 reports the implicit members of any struct holding nlohmann::json as
// throwing (json's destructor may allocate); nothing here throws.
// NOLINTNEXTLINE(bugprone-exception-escape)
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
  /// Reads the existing file (a torn last line from a crash is dropped and, with repair,
  /// the file is rewritten clean). cache: keep the events in memory (false for a finished
  /// job). Throws StoreError when the file exists but cannot be read.
  void open(const std::string& path, bool cache = true, bool repair = true);
  /// Appends and wakes every waiter; returns the new seq. sync: fdatasync the file.
  /// Throws StoreError naming the file (and the OS error) when the write fails;
  /// the event is then not part of the log.
  std::int64_t append(const std::string& type, nlohmann::json data, bool sync = false);
  /// Drops the in-memory copy (the job has finished); readers parse the file from now on.
  void release();
  bool cached() const;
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
  /// Calls visit on each event with seq > after, in order, until it returns false: from
  /// the cache, or from the file parsed again.
  void visit_after_locked(std::int64_t after, const std::function<bool(const Event&)>& visit) const;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::string path_;
  bool cached_ = true;
  std::vector<Event> events_;  ///< all events while cached_, else empty
  std::int64_t last_seq_ = 0;
  std::string last_type_;
  std::map<std::string, std::int64_t> counts_;  ///< events per type
};

}  // namespace shearcell::server

#include "shearcell/server/event_log.h"

#include <sstream>

#include "shearcell/server/daemon_log.h"

namespace shearcell::server {

void EventLog::open(const std::string& path) {
  std::lock_guard lock(mutex_);
  events_.clear();
  std::string text;
  if (DurableFile::read(path, text)) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      auto doc = nlohmann::json::parse(line, nullptr, false);
      // A crash can tear the last line; any line that does not parse ends the log.
      if (doc.is_discarded() || !doc.is_object() || !doc.contains("seq")) break;
      Event e;
      e.seq = doc.value("seq", std::int64_t{0});
      if (e.seq != static_cast<std::int64_t>(events_.size()) + 1) break;
      e.type = doc.value("type", "");
      e.time = doc.value("time", "");
      e.data = doc.value("data", nlohmann::json::object());
      e.line = line;
      events_.push_back(std::move(e));
    }
    // Rewrite a file whose tail was torn so appends continue from a clean line.
    std::string clean;
    for (const auto& e : events_) clean += e.line + "\n";
    if (clean.size() != text.size()) DurableFile::write_atomic(path, clean);
  }
  file_.open(path);
}

std::int64_t EventLog::append(const std::string& type, nlohmann::json data, bool sync) {
  std::int64_t seq = 0;
  {
    std::lock_guard lock(mutex_);
    Event e;
    e.seq = static_cast<std::int64_t>(events_.size()) + 1;
    e.type = type;
    e.time = rfc3339_now();
    e.data = std::move(data);
    nlohmann::json doc = {{"seq", e.seq}, {"type", e.type}, {"time", e.time}, {"data", e.data}};
    e.line = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    file_.append(e.line + "\n");
    if (sync) file_.sync();
    seq = e.seq;
    events_.push_back(std::move(e));
  }
  changed_.notify_all();
  return seq;
}

std::vector<EventLine> EventLog::lines_after(std::int64_t after, std::size_t limit) const {
  std::lock_guard lock(mutex_);
  std::vector<EventLine> out;
  const auto first = static_cast<std::size_t>(std::max<std::int64_t>(after, 0));
  for (std::size_t i = first; i < events_.size(); ++i) {
    out.push_back({events_[i].seq, events_[i].type, events_[i].line});
    if (limit > 0 && out.size() >= limit) break;
  }
  return out;
}

EventPage EventLog::observables_after(std::int64_t after, std::size_t limit) const {
  std::lock_guard lock(mutex_);
  EventPage page;
  const auto first = static_cast<std::size_t>(std::max<std::int64_t>(after, 0));
  page.next = std::max<std::int64_t>(after, 0);
  for (std::size_t i = first; i < events_.size(); ++i) {
    const auto& e = events_[i];
    page.next = e.seq;
    if (e.type != "observables") continue;
    page.items.push_back({{"seq", e.seq}, {"type", e.type}, {"time", e.time}, {"data", e.data}});
    if (limit > 0 && page.items.size() >= limit) break;
  }
  if (page.next > static_cast<std::int64_t>(events_.size()))
    page.next = static_cast<std::int64_t>(events_.size());
  return page;
}

bool EventLog::wait_beyond(std::int64_t after, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout,
                    [&] { return static_cast<std::int64_t>(events_.size()) > after; });
  return static_cast<std::int64_t>(events_.size()) > after;
}

void EventLog::wake_all() const {
  changed_.notify_all();
}

std::int64_t EventLog::last_seq() const {
  std::lock_guard lock(mutex_);
  return static_cast<std::int64_t>(events_.size());
}

std::int64_t EventLog::count(const std::string& type) const {
  std::lock_guard lock(mutex_);
  std::int64_t n = 0;
  for (const auto& e : events_) n += e.type == type ? 1 : 0;
  return n;
}

bool EventLog::has_end() const {
  std::lock_guard lock(mutex_);
  return !events_.empty() && events_.back().type == "end";
}

void EventLog::close() {
  std::lock_guard lock(mutex_);
  file_.close();
}

}  // namespace shearcell::server

#include "shearcell/server/event_log.h"

#include <cerrno>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "shearcell/server/daemon_log.h"

namespace shearcell::server {
namespace {

// Parses the log text: the events in order, stopping at the first line that is not the
// next event (a crash can tear the last line). `clean_size` is the length of the good part.
std::vector<Event> parse_events(const std::string& text, std::size_t& clean_size) {
  std::vector<Event> events;
  clean_size = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // no newline yet: torn
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (line.empty()) {
      clean_size = pos;
      continue;
    }
    auto doc = nlohmann::json::parse(line, nullptr, false);
    if (doc.is_discarded() || !doc.is_object() || !doc.contains("seq")) break;
    Event e;
    e.seq = doc.value("seq", std::int64_t{0});
    if (e.seq != static_cast<std::int64_t>(events.size()) + 1) break;
    e.type = doc.value("type", "");
    e.time = doc.value("time", "");
    e.data = doc.value("data", nlohmann::json::object());
    e.line = std::move(line);
    events.push_back(std::move(e));
    clean_size = pos;
  }
  return events;
}

bool read_log(const std::string& path, std::string& text) {
  errno = 0;
  if (DurableFile::read(path, text)) return true;
  if (errno == ENOENT || errno == 0) {
    text.clear();
    return false;
  }
  throw StoreError("cannot read " + path + ": " + std::strerror(errno), errno);
}

}  // namespace

void EventLog::open(const std::string& path, bool cache, bool repair) {
  std::lock_guard lock(mutex_);
  path_ = path;
  cached_ = cache;
  events_.clear();
  counts_.clear();
  last_seq_ = 0;
  last_type_.clear();
  std::string text;
  if (!read_log(path, text)) return;
  std::size_t clean_size = 0;
  std::vector<Event> events = parse_events(text, clean_size);
  // Rewrite a file whose tail was torn so appends continue from a clean line.
  if (repair && clean_size != text.size())
    DurableFile::write_atomic(path, text.substr(0, clean_size));
  for (const auto& e : events) ++counts_[e.type];
  if (!events.empty()) {
    last_seq_ = events.back().seq;
    last_type_ = events.back().type;
  }
  if (cache) events_ = std::move(events);
}

std::int64_t EventLog::append(const std::string& type, nlohmann::json data, bool sync) {
  std::int64_t seq = 0;
  {
    std::lock_guard lock(mutex_);
    Event e;
    e.seq = last_seq_ + 1;
    e.type = type;
    e.time = rfc3339_now();
    e.data = std::move(data);
    nlohmann::json doc = {{"seq", e.seq}, {"type", e.type}, {"time", e.time}, {"data", e.data}};
    e.line = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    if (!AppendFile::append_to(path_, e.line + "\n", sync))
      throw StoreError("cannot append to " + path_ + ": " + std::strerror(errno), errno);
    seq = last_seq_ = e.seq;
    last_type_ = e.type;
    ++counts_[e.type];
    if (cached_) events_.push_back(std::move(e));
  }
  changed_.notify_all();
  return seq;
}

void EventLog::release() {
  std::lock_guard lock(mutex_);
  cached_ = false;
  std::vector<Event>().swap(events_);
}

bool EventLog::cached() const {
  std::lock_guard lock(mutex_);
  return cached_;
}

void EventLog::visit_after_locked(std::int64_t after,
                                  const std::function<bool(const Event&)>& visit) const {
  const auto first = static_cast<std::size_t>(std::max<std::int64_t>(after, 0));
  if (cached_) {
    for (std::size_t i = first; i < events_.size(); ++i)
      if (!visit(events_[i])) return;
    return;
  }
  std::string text;
  if (first >= static_cast<std::size_t>(last_seq_) || !read_log(path_, text)) return;
  std::size_t clean_size = 0;
  const std::vector<Event> all = parse_events(text, clean_size);
  for (std::size_t i = first; i < all.size(); ++i)
    if (!visit(all[i])) return;
}

std::vector<EventLine> EventLog::lines_after(std::int64_t after, std::size_t limit) const {
  std::lock_guard lock(mutex_);
  std::vector<EventLine> out;
  visit_after_locked(after, [&](const Event& e) {
    out.push_back({e.seq, e.type, e.line});
    return limit == 0 || out.size() < limit;
  });
  return out;
}

EventPage EventLog::observables_after(std::int64_t after, std::size_t limit) const {
  std::lock_guard lock(mutex_);
  EventPage page;
  page.next = std::min(std::max<std::int64_t>(after, 0), last_seq_);
  visit_after_locked(after, [&](const Event& e) {
    page.next = e.seq;
    if (e.type != "observables") return true;
    page.items.push_back({{"seq", e.seq}, {"type", e.type}, {"time", e.time}, {"data", e.data}});
    return limit == 0 || page.items.size() < limit;
  });
  return page;
}

bool EventLog::wait_beyond(std::int64_t after, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return last_seq_ > after; });
  return last_seq_ > after;
}

void EventLog::wake_all() const {
  changed_.notify_all();
}

std::int64_t EventLog::last_seq() const {
  std::lock_guard lock(mutex_);
  return last_seq_;
}

std::int64_t EventLog::count(const std::string& type) const {
  std::lock_guard lock(mutex_);
  auto it = counts_.find(type);
  return it == counts_.end() ? 0 : it->second;
}

bool EventLog::has_end() const {
  std::lock_guard lock(mutex_);
  return last_type_ == "end";
}

void EventLog::close() {
  release();
}

}  // namespace shearcell::server

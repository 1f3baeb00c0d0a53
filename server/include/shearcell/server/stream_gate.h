// Counts the requests that hold an HTTP thread for long (event streams, long-polls).
// cpp-httplib gives each connection a pooled thread and queues the rest without limit,
// so the cap must stay below the pool size or a few streams starve every other request.
#pragma once

#include <atomic>
#include <memory>

namespace shearcell::server {

class StreamGate {
 public:
  explicit StreamGate(int cap) : cap_(cap) {}
  /// A ticket that frees its slot when the last copy goes; null when the cap is reached.
  std::shared_ptr<void> try_acquire();
  int active() const { return active_.load(); }
  int cap() const { return cap_; }

 private:
  const int cap_;
  std::atomic<int> active_{0};
};

}  // namespace shearcell::server

#include "shearcell/server/stream_gate.h"

namespace shearcell::server {

std::shared_ptr<void> StreamGate::try_acquire() {
  int current = active_.load();
  do {
    if (current >= cap_) return nullptr;
  } while (!active_.compare_exchange_weak(current, current + 1));
  return std::shared_ptr<void>(this, [](StreamGate* gate) { gate->active_.fetch_sub(1); });
}

}  // namespace shearcell::server

#include "shearcell/server/id_generator.h"

#include <chrono>
#include <cstdio>
#include <random>

namespace shearcell::server {

std::string IdGenerator::next(char prefix) {
  static std::mutex mutex;
  static std::uint64_t last = 0;
  static std::mt19937_64 rng{std::random_device{}()};
  std::lock_guard lock(mutex);
  const auto now =
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  // Strictly increasing, even within one millisecond or after a clock step back.
  last = now > last ? now : last + 1;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%c%012llx%08x", prefix,
                static_cast<unsigned long long>(last & 0xffffffffffffULL),
                static_cast<unsigned>(rng() & 0xffffffffu));
  return buf;
}

bool IdGenerator::valid(const std::string& id, char prefix) {
  if (id.size() != 21 || id[0] != prefix) return false;
  for (std::size_t i = 1; i < id.size(); ++i) {
    const char c = id[i];
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

}  // namespace shearcell::server

// Server-generated ids: a prefix letter, 12 hex digits of a strictly increasing
// millisecond clock (so lexical order is creation order) and 8 random hex digits.
// Ids are checked against this pattern before they come near a file path.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>

namespace shearcell::server {

class IdGenerator {
 public:
  /// prefix 'j' for jobs, 's' for sweeps.
  static std::string next(char prefix);
  /// Exactly the generated shape: prefix + 20 lowercase hex digits. Nothing else passes.
  static bool valid(const std::string& id, char prefix);
};

}  // namespace shearcell::server

// The state hash (Simulation::state_hash): FNV-1a over the bytes of the dynamic state,
// so two runs that agree to the bit hash alike. Tests and `shearcell run` compare it
// across threads, resumes and versions.
#pragma once

#include <cstdint>

#include "world.h"

namespace shearcell {

std::uint64_t state_hash(const World& w, const RunCursor& cursor);

}  // namespace shearcell

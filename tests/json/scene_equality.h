// Field-by-field comparison of two scenes (scene.h has no operator==), naming the first
// field that differs, so a round trip cannot hide a field the writer forgets.
#pragma once

#include <string>

#include "shearcell/scene.h"

namespace shearcell::json::testing {

/// "" when equal, else the path of the first differing field ("protocol[1].strain").
std::string first_difference(const Scene& a, const Scene& b);

}  // namespace shearcell::json::testing

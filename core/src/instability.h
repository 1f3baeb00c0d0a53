// The failures of a step gone bad (physics.md "Failure"): overlaps beyond
// integration.max_overlap and a non-finite state, each with a hint on what to change.
#pragma once

#include <cstdint>

#include "force_pass.h"
#include "shearcell/simulation.h"
#include "world.h"

namespace shearcell {

/// An overlap h/R_ij above integration.max_overlap in the pass of step `step`.
Failure overlap_failure(const PassTally& tally, double max_overlap, double dt_over_t_c,
                        std::int64_t step);

/// The state became NaN or infinite in step `step`; names the first such disc.
Failure nonfinite_failure(const World& w, double dt_over_t_c, std::int64_t step);

}  // namespace shearcell

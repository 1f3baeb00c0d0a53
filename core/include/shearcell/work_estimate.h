// How much work a scene asks for, before it runs: steps and output bytes, from its stages,
// its output intervals and the engine's own time step (choose_time_step on the scene's
// smallest and largest discs). The service refuses scenes beyond its limits with this.
// Estimates, not promises: compress and relax end on criteria (they count their
// max_steps, or the engine's own progress estimate), a "seconds" interval is not counted,
// and a packing loaded from a file is counted only through what the scene says.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "shearcell/scene.h"

namespace shearcell {

struct WorkEstimate {
  double steps = 0;         ///< all stages together
  double output_bytes = 0;  ///< trajectory frames, observable records, checkpoints
  double dt = 0;            ///< the time step the engine would choose (0: not known yet)
  double disc_count = 0;    ///< free discs plus an allowance for wall discs
  /// The stage with the most steps, and the stage writing the most bytes.
  std::size_t busiest_stage = 0;
  std::size_t largest_output_stage = 0;
  std::string busiest_stage_reason;  ///< e.g. "strain 1e6 at shear rate 1e-12 with dt 4e-3"
};

WorkEstimate estimate_work(const Scene& scene);

}  // namespace shearcell

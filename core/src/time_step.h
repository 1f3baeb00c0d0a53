// The time step: absolute, or a fraction of the contact time t_c = pi sqrt(m_ij / k_eff) of
// the lightest pair (physics.md "Integration").
#pragma once

#include <optional>

#include "shearcell/disc_state.h"
#include "shearcell/scene.h"
#include "shearcell/simulation.h"

namespace shearcell {

struct TimeStepChoice {
  double t_c = 0;
  double dt = 0;
  std::optional<Failure> failure;
};

TimeStepChoice choose_time_step(const Scene& scene, const DiscState& discs);

}  // namespace shearcell

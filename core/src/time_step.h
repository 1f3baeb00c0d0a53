// The time step: absolute, or a fraction of the shortest period among the modes the scene
// models (physics.md "Integration", turn 2): the normal contact time t_c of the lightest
// pair, and the half periods of its tangential and rolling springs.
#pragma once

#include <optional>

#include "shearcell/disc_state.h"
#include "shearcell/scene.h"
#include "shearcell/simulation.h"

namespace shearcell {

/// Half periods pi / omega of the lightest pair's modes; 0 where the scene lacks the mode.
struct ModePeriods {
  double normal = 0;      ///< t_c = pi sqrt(m_ij / k_eff)
  double tangential = 0;  ///< pi sqrt(m_t / (k_t R_ij)), 1/m_t = sum (1/m + R^2/J) = 3/m_ij
  double rolling = 0;     ///< pi sqrt(J_ij / (k_r R_ij^3)), J_ij = (1/J_i + 1/J_j)^-1
  /// pi / rate of the fastest damping: the relative velocity of the pair decays at gamma_n,
  /// 3 gamma_t (tangential, with the spin) and gamma_r m_ij R_ij^2 / J_ij = gamma_r / 2
  /// (rolling). The damping is explicit: an overdamped contact needs rate x dt << 1.
  double damping = 0;
  /// The shortest of the periods above and its name ("normal", "tangential", "rolling",
  /// "damping").
  double shortest() const;
  const char* shortest_mode() const;
};

struct TimeStepChoice {
  double t_c = 0;  ///< the normal contact time (physics.md's t_c)
  ModePeriods periods;
  double characteristic_overlap_ratio = 0;  ///< h* / R_ij of the lightest pair (hertz)
  double dt = 0;
  std::optional<Failure> failure;
};

TimeStepChoice choose_time_step(const Scene& scene, const DiscState& discs);

}  // namespace shearcell

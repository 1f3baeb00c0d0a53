// The protocol's fixed rates and defaults, shared by the run loop (simulation.cpp) and the
// work estimate the service checks scenes with (work_estimate.cpp).
#pragma once

namespace shearcell {

/// Compression closes the box (or lowers the top wall) at this strain rate in units of
/// 1/t_c, slow enough to stay near equilibrium, fast enough to take ~1e4 steps.
inline constexpr double kCompressionRatePerContactTime = 1e-3;
/// Default output interval, in steps, when the scene gives none.
inline constexpr double kDefaultObservablesSteps = 1000;

}  // namespace shearcell

// Accumulates the run's diagnostics (shearcell/run_diagnostics.h) as the engine steps:
// the energy balance W = dKE + dU + D stage by stage, and the overlap and sliding figures
// of each record; finish() turns figures beyond the limits into warnings.
#pragma once

#include <cstdint>
#include <optional>

#include "shearcell/observables.h"
#include "shearcell/run_diagnostics.h"
#include "shearcell/scene.h"
#include "shearcell/simulation.h"

namespace shearcell {

/// Energy held by the grains and their contacts at one instant.
struct HeldEnergy {
  double kinetic = 0;  ///< translation (peculiar for Lees-Edwards) and rotation of free discs
  double elastic = 0;  ///< normal overlaps and springs
  double total() const { return kinetic + elastic; }
};

/// What the time step is compared with: the periods of the run and the normal law.
struct PeriodModel {
  double dt = 0;
  double t_c = 0;  ///< normal contact time at the characteristic overlap (0: none)
  double t_tangential = 0, t_rolling = 0, t_damping = 0;
  bool hertz = true;
  double characteristic_overlap_ratio = 0;  ///< h* / R_ij of the lightest pair (hertz)
  std::string time_step_mode;
};

class DiagnosticsTracker {
 public:
  void start(std::int64_t step, const PeriodModel& periods, double energy_floor);

  bool balancing() const { return in_stage_; }
  /// A stage the balance covers begins (after the protocol changed the state) or ends.
  void begin_stage(const HeldEnergy& now);
  void end_stage(const HeldEnergy& now);
  void add_step(double boundary_work, double dissipation) {
    stage_work_ += boundary_work;
    stage_dissipation_ += dissipation;
    ++steps_;
  }
  void add_record(const ObservableRecord& record);
  /// A failure when the energy now exceeds what the boundaries supplied by far.
  std::optional<Failure> check_gain(const HeldEnergy& now, std::int64_t step) const;

  RunDiagnostics finish() const;

 private:
  PeriodModel periods_;
  double energy_floor_ = 0;
  RunDiagnostics totals_;
  bool in_stage_ = false;
  HeldEnergy stage_start_;
  double stage_work_ = 0, stage_dissipation_ = 0, held_max_ = 0;
  std::int64_t steps_ = 0;
  double overlap_sum_ = 0, sliding_sum_ = 0;
  std::int64_t sliding_records_ = 0;
};

}  // namespace shearcell

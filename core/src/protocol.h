// The protocol's stage runner (physics.md "Protocol", scene.md "protocol"): which stage
// runs, when it ends (steps, strain, time, or its criteria), when its cap fails the run,
// when a compression hands over to pressure control, and how far the run has come.
#pragma once

#include <cstdint>
#include <optional>

#include "shearcell/scene.h"
#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"
#include "world.h"

namespace shearcell {

class StageRunner {
 public:
  StageRunner(const Scene& scene, RunCursor& cursor) : scene_(scene), cursor_(cursor) {}

  /// The stage the cursor is in; null once the protocol is done.
  const Stage* stage() const {
    return cursor_.stage_index < static_cast<int>(scene_.protocol.size())
               ? &scene_.protocol[static_cast<std::size_t>(cursor_.stage_index)]
               : nullptr;
  }
  /// gamma_dot of a shear stage: given, or I sqrt(sigma/rho) / <d>.
  double shear_rate(const Stage& st, double mean_diameter) const;
  /// Resets the cursor's stage counters for the stage it now points at.
  void begin_stage();
  /// Has the stage reached its end? (compress also counts its consecutive passed checks.)
  bool done(const Stage& st, const World& w);
  /// compress and relax end on criteria; max_steps caps them, and reaching it is a failure
  /// that says which criterion did not hold.
  std::optional<Failure> cap_reached(const Stage& st, const World& w) const;
  /// Compress phase 0 is over: hand over to pressure control (or stop at the fraction).
  bool compress_target_met(const Stage& st, const World& w) const;
  /// The strain one step adds in this stage.
  double step_strain(const Stage* st, const World& w, double dt) const;
  /// The run's progress and its estimated total steps.
  Progress progress(const World& w, StepTimes times, double wall_s, double rate) const;

  /// The observer declared the critical state of this shear stage (until.critical_state).
  /// Not in the cursor: a resumed run asks again at its next record.
  bool observer_ended_stage = false;

 private:
  bool target_reached(const Stage& st, const World& w) const;
  bool compression_done(const Stage& st, const World& w);
  bool criteria_met(const Stage& st, const World& w) const;
  /// The held pressure within the stage's tolerance (true when it asks for none).
  bool pressure_held(const Stage& st, const World& w) const;
  std::int64_t estimated_stage_steps(const Stage& st, const World& w, StepTimes times) const;
  double confining() const { return scene_.boundary.confining_pressure.value_or(0.0); }

  const Scene& scene_;
  RunCursor& cursor_;
};

}  // namespace shearcell

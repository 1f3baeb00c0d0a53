// When the run hands out its outputs (scene.md "output"): observables records and frames
// on steps, strain, simulated time or wall seconds; checkpoints likewise. The schedule
// lives in the cursor (next_observables, next_frame, next_checkpoint), so a resumed run
// keeps it.
#pragma once

#include <optional>

#include "shearcell/scene.h"
#include "shearcell/snapshot.h"

namespace shearcell {

class OutputSchedule {
 public:
  OutputSchedule(const Output& output, RunCursor& cursor) : output_(output), cursor_(cursor) {}

  /// Will a record or a frame be due once the next step (of this strain and dt) is taken?
  /// Such a step runs the recording force pass.
  bool record_due_after_step(double step_strain, double dt) const;

  struct Due {
    bool observables = false, frame = false, checkpoint = false;
  };
  /// What is due now (a record and a frame only after a recording pass), advancing the
  /// schedule past it.
  Due take_due(bool recorded, double wall_seconds);

  bool has_checkpoints() const { return output_.checkpoint_every.has_value(); }

 private:
  Interval observables_interval() const;
  double clock(IntervalUnit unit, double wall_seconds) const;
  bool due_after_step(const std::optional<Interval>& interval, double next, double step_strain,
                      double dt) const;

  const Output& output_;
  RunCursor& cursor_;
};

}  // namespace shearcell

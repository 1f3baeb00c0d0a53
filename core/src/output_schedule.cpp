#include "output_schedule.h"

#include "protocol_constants.h"

namespace shearcell {

namespace {

void advance_next(double& next, const Interval& interval, double clock_now) {
  while (next <= clock_now * (1 + 1e-12) + 1e-300) next += interval.value;
}

}  // namespace

Interval OutputSchedule::observables_interval() const {
  return output_.observables_every.value_or(
      Interval{IntervalUnit::steps, kDefaultObservablesSteps});
}

double OutputSchedule::clock(IntervalUnit unit, double wall_seconds) const {
  switch (unit) {
    case IntervalUnit::steps:
      return double(cursor_.step);
    case IntervalUnit::strain:
      return cursor_.strain;
    case IntervalUnit::time:
      return cursor_.time;
    case IntervalUnit::seconds:
      return wall_seconds;
  }
  return 0;
}

bool OutputSchedule::due_after_step(const std::optional<Interval>& interval, double next,
                                    double step_strain, double dt) const {
  if (!interval) return false;
  double c = 0;
  switch (interval->unit) {
    case IntervalUnit::steps:
      c = double(cursor_.step + 1);
      break;
    case IntervalUnit::strain:
      c = cursor_.strain + step_strain;
      break;
    case IntervalUnit::time:
      c = cursor_.time + dt;
      break;
    case IntervalUnit::seconds:
      return false;
  }
  return c >= next * (1 - 1e-12);
}

bool OutputSchedule::record_due_after_step(double step_strain, double dt) const {
  return due_after_step(observables_interval(), cursor_.next_observables, step_strain, dt) ||
         due_after_step(output_.frames_every, cursor_.next_frame, step_strain, dt);
}

OutputSchedule::Due OutputSchedule::take_due(bool recorded, double wall_seconds) {
  Due due;
  const Interval oi = observables_interval();
  if (recorded && clock(oi.unit, wall_seconds) >= cursor_.next_observables * (1 - 1e-12)) {
    due.observables = true;
    advance_next(cursor_.next_observables, oi, clock(oi.unit, wall_seconds));
  }
  const auto& fi = output_.frames_every;
  if (fi && recorded && clock(fi->unit, wall_seconds) >= cursor_.next_frame * (1 - 1e-12)) {
    due.frame = true;
    advance_next(cursor_.next_frame, *fi, clock(fi->unit, wall_seconds));
  }
  const auto& ci = output_.checkpoint_every;
  if (ci && clock(ci->unit, wall_seconds) >= cursor_.next_checkpoint) {
    due.checkpoint = true;
    advance_next(cursor_.next_checkpoint, *ci, clock(ci->unit, wall_seconds));
  }
  return due;
}

}  // namespace shearcell

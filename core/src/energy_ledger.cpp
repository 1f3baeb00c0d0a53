#include "energy_ledger.h"

namespace shearcell {

HeldEnergy EnergyLedger::held(const World& w, const LawParameters& laws) {
  HeldEnergy e;
  const DiscState& d = w.d;
  const bool le = w.lees_edwards();
  for (std::size_t i = 0; i < w.free_count; ++i) {
    const double ux = d.vx[i] - (le ? w.streaming_vx(d.y[i]) : 0);
    e.kinetic += 0.5 * d.mass[i] * (ux * ux + d.vy[i] * d.vy[i]);
  }
  e.kinetic += w.rotational_energy();
  e.elastic = contact_elastic_energy(d, w.list, w.geometry(), laws);
  return e;
}

void EnergyLedger::start(const World& w, const RunInfo& info, StepTimes times, bool hertz,
                         double characteristic_overlap_ratio, std::int64_t step) {
  PeriodModel periods;
  periods.dt = times.dt;
  periods.t_c = times.t_c;
  periods.t_tangential = info.t_tangential;
  periods.t_rolling = info.t_rolling;
  periods.t_damping = info.t_damping;
  periods.time_step_mode = info.time_step_mode;
  periods.hertz = hertz;
  periods.characteristic_overlap_ratio = characteristic_overlap_ratio;
  double floor = 0;
  const double period = info.time_step_period > 0 ? info.time_step_period : 50 * times.dt;
  for (std::size_t i = 0; i < w.free_count; ++i) {
    const double v = 1e-6 * w.d.radius[i] / period;
    floor += 0.5 * w.d.mass[i] * v * v;
  }
  tracker.start(step, periods, floor);
}

void EnergyLedger::begin_stage(const Stage* st, const World& w, const LawParameters& laws) {
  if (!st || st->kind == StageKind::compress) return;
  have_load_ = false;
  tracker.begin_stage(held(w, laws));
}

double EnergyLedger::boundary_work_of_step(const World& w, const double (&virial)[2][2],
                                           double kinetic_xy, double box_work, double dt) {
  const CellState& cell = w.cell;
  double load[2] = {0, 0}, work = box_work;
  if (w.walls()) {
    load[0] = cell.wall_fx;
    load[1] = cell.wall_fy;
  } else if (lees_edwards_shear(w)) {
    load[0] = virial[0][1] + kinetic_xy;
  }
  const double mean[2] = {have_load_ ? 0.5 * (previous_load_[0] + load[0]) : load[0],
                          have_load_ ? 0.5 * (previous_load_[1] + load[1]) : load[1]};
  if (w.walls())
    work -= (mean[0] * cell.top_vx + mean[1] * cell.top_vy) * dt;  // wall velocity of the drift
  else if (lees_edwards_shear(w))
    work -= cell.shear_rate * mean[0] * dt;
  previous_load_[0] = load[0];
  previous_load_[1] = load[1];
  have_load_ = true;
  return work;
}

}  // namespace shearcell

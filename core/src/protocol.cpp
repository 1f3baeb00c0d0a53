#include "protocol.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "cell_control.h"
#include "message_number.h"
#include "protocol_constants.h"

namespace shearcell {

namespace {

/// How often (in steps) the stop criteria of compress and relax are evaluated.
constexpr std::int64_t kCriteriaEvery = 50;
/// Compression under pressure control ends after this many consecutive passed checks.
constexpr std::int32_t kConsecutiveChecks = 4;
/// Relative pressure tolerance of a compress stage whose `until` names none.
constexpr double kDefaultPressureTolerance = 0.05;

}  // namespace

double StageRunner::shear_rate(const Stage& st, double mean_diameter) const {
  if (st.shear_rate) return *st.shear_rate;
  if (st.inertial_number && confining() > 0)
    return *st.inertial_number * std::sqrt(confining() / scene_.particles.density) / mean_diameter;
  return 0;
}

void StageRunner::begin_stage() {
  cursor_.stage_step = 0;
  cursor_.stage_time = 0;
  cursor_.stage_strain = 0;
  observer_ended_stage = false;
  cursor_.compress_phase = 0;
}

bool StageRunner::done(const Stage& st, const World& w) {
  switch (st.kind) {
    case StageKind::shear:
      if (observer_ended_stage) return true;
      if (st.strain) return cursor_.stage_strain >= *st.strain * (1 - 1e-12);
      return st.steps && cursor_.stage_step >= *st.steps;
    case StageKind::run:
      if (st.steps) return cursor_.stage_step >= *st.steps;
      return st.time && cursor_.stage_time >= *st.time * (1 - 1e-12);
    case StageKind::relax:
      if (st.steps && cursor_.stage_step >= *st.steps) return true;
      return cursor_.stage_step % kCriteriaEvery == 0 && criteria_met(st, w);
    case StageKind::compress:
      return compression_done(st, w);
  }
  return true;
}

std::optional<Failure> StageRunner::cap_reached(const Stage& st, const World& w) const {
  if (st.kind != StageKind::compress && st.kind != StageKind::relax) return std::nullopt;
  if (!st.max_steps || cursor_.stage_step < *st.max_steps) return std::nullopt;
  Failure f;
  f.kind = "resource_limit";
  f.step = cursor_.step;
  f.message = std::string(to_string(st.kind)) + " stage " + std::to_string(cursor_.stage_index) +
              " reached max_steps = " + std::to_string(*st.max_steps) +
              " before its criteria held: kinetic energy per disc " +
              message_number(w.kinetic_energy_per_disc());
  if (confining() > 0)
    f.message +=
        ", pressure " + message_number(w.held_pressure()) + " for " + message_number(confining());
  if (st.kind == StageKind::compress)
    f.message += ", solid fraction " + message_number(w.solid_fraction());
  // The hint names only what can help: a packing already at its pressure is still
  // settling (slow rearrangements, not a numerical floor), and a stage already without
  // friction cannot drop it.
  const bool at_pressure = st.kind == StageKind::compress && compresses_to_pressure(scene_, st) &&
                           target_reached(st, w) && pressure_held(st, w);
  const ContactModel& laws = st.contact ? *st.contact : scene_.contact;
  const bool frictional = laws.tangential && laws.tangential->mu_static > 0;
  f.hint = at_pressure ? "the pressure holds its target and the discs are still settling: "
                         "raise max_steps or loosen until.kinetic_energy_per_disc"
                       : "raise max_steps, loosen until.kinetic_energy_per_disc or "
                         "until.pressure_tolerance";
  if (frictional)
    f.hint += ", or compress without friction (a stage contact override) for a faster start";
  return f;
}

bool StageRunner::target_reached(const Stage& st, const World& w) const {
  if (st.solid_fraction) return w.solid_fraction() >= *st.solid_fraction * (1 - 1e-9);
  if (scene_.boundary.solid_fraction)
    return w.solid_fraction() >= *scene_.boundary.solid_fraction * (1 - 1e-9);
  return cursor_.compress_phase >= 1;
}

/// Compress ends once the target is reached and the criteria hold. Under pressure control
/// they must hold on kConsecutiveChecks checks in a row (compress_phase - 1 counts them),
/// so a momentary pressure spike in a loose packing does not end it.
bool StageRunner::compression_done(const Stage& st, const World& w) {
  if (!target_reached(st, w) || cursor_.stage_step % kCriteriaEvery != 0) return false;
  const bool to_pressure = compresses_to_pressure(scene_, st);
  if (!criteria_met(st, w)) {
    if (to_pressure) cursor_.compress_phase = 1;
    return false;
  }
  if (!to_pressure) return true;
  return ++cursor_.compress_phase > kConsecutiveChecks;
}

bool StageRunner::criteria_met(const Stage& st, const World& w) const {
  const auto& u = st.until;
  if (u.kinetic_energy_per_disc && w.kinetic_energy_per_disc() > *u.kinetic_energy_per_disc)
    return false;
  return pressure_held(st, w);
}

bool StageRunner::pressure_held(const Stage& st, const World& w) const {
  const auto& u = st.until;
  double tolerance = u.pressure_tolerance.value_or(0);
  if (st.kind == StageKind::compress && compresses_to_pressure(scene_, st) && !u.pressure_tolerance)
    tolerance = kDefaultPressureTolerance;
  return tolerance <= 0 || confining() <= 0 ||
         std::abs(w.held_pressure() - confining()) <= tolerance * confining();
}

bool StageRunner::compress_target_met(const Stage& st, const World& w) const {
  if (st.solid_fraction || scene_.boundary.solid_fraction) return target_reached(st, w);
  // The bulk stress, not the wall force: a grain caught by the closing wall must not count.
  if (w.walls()) return w.cell.stress_yy >= confining();
  return 0.5 * (w.cell.stress_xx + w.cell.stress_yy) >= confining();
}

double StageRunner::step_strain(const Stage* st, const World& w, double dt) const {
  if (!st || st->kind != StageKind::shear) return 0;
  if (w.walls()) {
    const double gap = w.cell.top_y - w.cell.bottom_y;
    return gap > 0 ? w.cell.top_vx * dt / gap : 0;
  }
  return w.cell.shear_rate * dt;
}

std::int64_t StageRunner::estimated_stage_steps(const Stage& st, const World& w,
                                                StepTimes times) const {
  const double rate = std::abs(shear_rate(st, w.mean_diameter));
  const double dt = times.dt;
  switch (st.kind) {
    case StageKind::shear:
      if (st.steps) return *st.steps;
      return rate > 0 && st.strain ? std::int64_t(*st.strain / (rate * dt)) : 0;
    case StageKind::run:
      if (st.steps) return *st.steps;
      return st.time ? std::int64_t(*st.time / dt) : 0;
    case StageKind::relax:
      return st.steps.value_or(10000);
    case StageKind::compress: {
      const double r = kCompressionRatePerContactTime / times.contact_time();
      const double target =
          st.solid_fraction.value_or(scene_.boundary.solid_fraction.value_or(0.84));
      const double now = std::max(1e-6, w.solid_fraction());
      const double strain = std::max(0.0, 0.5 * std::log(target / now));
      return std::int64_t(strain / (r * dt)) + 5000;
    }
  }
  return 0;
}

Progress StageRunner::progress(const World& w, StepTimes times, double wall_s, double rate) const {
  Progress p;
  const Stage* st = stage();
  p.stage = st ? to_string(st->kind) : "end";
  p.stage_index = cursor_.stage_index;
  p.stage_count = static_cast<int>(scene_.protocol.size());
  p.step = cursor_.step;
  std::int64_t total = cursor_.step;
  for (std::size_t k = static_cast<std::size_t>(std::max(0, cursor_.stage_index));
       k < scene_.protocol.size(); ++k) {
    const Stage& later = scene_.protocol[k];
    const auto est = estimated_stage_steps(later, w, times);
    const bool open_ended =
        later.kind == StageKind::compress || (later.kind == StageKind::relax && !later.steps);
    // An open-ended stage that outlives its estimate is assumed a quarter from its end.
    const auto left = open_ended
                          ? std::max<std::int64_t>(est - cursor_.stage_step, cursor_.stage_step / 4)
                          : std::max<std::int64_t>(est - cursor_.stage_step, 0);
    total += static_cast<int>(k) == cursor_.stage_index ? left : est;
  }
  p.total_steps = total;
  p.strain = cursor_.strain;
  double target = 0;
  for (const auto& s : scene_.protocol)
    if (s.kind == StageKind::shear && s.strain) target += *s.strain;
  p.target_strain = target;
  p.fraction = total > 0 ? std::min(1.0, double(cursor_.step) / double(total)) : 0.0;
  p.sim_time = cursor_.time;
  p.wall_elapsed_s = wall_s;
  p.steps_per_second = rate;
  p.eta_s = rate > 0 ? double(total - cursor_.step) / rate : -1;
  return p;
}

}  // namespace shearcell

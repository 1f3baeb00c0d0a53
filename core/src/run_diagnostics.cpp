#include "run_diagnostics.h"
#include "message_number.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace shearcell {

namespace {

std::string number(double v) {
  return message_number(v, 3);
}

}  // namespace

void DiagnosticsTracker::start(std::int64_t step, const PeriodModel& periods, double energy_floor) {
  *this = DiagnosticsTracker();
  periods_ = periods;
  energy_floor_ = energy_floor;
  totals_.from_step = step;
}

void DiagnosticsTracker::begin_stage(const HeldEnergy& now) {
  in_stage_ = true;
  stage_start_ = now;
  stage_work_ = 0;
  stage_dissipation_ = 0;
  held_max_ = std::max(held_max_, now.total());
}

void DiagnosticsTracker::end_stage(const HeldEnergy& now) {
  if (!in_stage_) return;
  in_stage_ = false;
  EnergyBalance& e = totals_.energy;
  e.boundary_work += stage_work_;
  e.dissipation += stage_dissipation_;
  e.kinetic_change += now.kinetic - stage_start_.kinetic;
  e.elastic_change += now.elastic - stage_start_.elastic;
  held_max_ = std::max(held_max_, now.total());
}

void DiagnosticsTracker::add_record(const ObservableRecord& r) {
  ++totals_.records;
  totals_.max_overlap = std::max(totals_.max_overlap, r.max_overlap);
  totals_.large_overlap_fraction =
      std::max(totals_.large_overlap_fraction, r.large_overlap_fraction);
  overlap_sum_ += r.mean_overlap;
  if (r.stage != "compress") {
    sliding_sum_ += r.sliding_fraction;
    ++sliding_records_;
  }
}

std::optional<Failure> DiagnosticsTracker::check_gain(const HeldEnergy& now,
                                                      std::int64_t step) const {
  if (!in_stage_) return std::nullopt;
  const double supplied = stage_work_ - stage_dissipation_;
  const double unexplained = now.total() - stage_start_.total() - supplied;
  const double scale =
      std::max({stage_start_.total(), std::abs(stage_work_), stage_dissipation_, energy_floor_});
  if (!(unexplained > diagnostic_limits::max_unexplained_gain * scale)) return std::nullopt;
  Failure f;
  f.kind = "numerical_instability";
  f.step = step;
  f.message = "the energy of the grains grew without a source: " + number(now.total()) +
              " held against " + number(stage_start_.total()) + " at the start of the stage, " +
              number(stage_work_) + " supplied by the boundaries and " +
              number(stage_dissipation_) + " dissipated";
  f.hint =
      "the time step is too large for the stiffest spring: lower integration.dt_fraction (or "
      "integration.dt), or soften contact.tangential.stiffness / contact.rolling.stiffness";
  return f;
}

RunDiagnostics DiagnosticsTracker::finish() const {
  RunDiagnostics out = totals_;
  out.time_step_mode = periods_.time_step_mode;
  EnergyBalance& e = out.energy;
  e.steps = steps_;
  e.scale = std::max({std::abs(e.boundary_work), e.dissipation, held_max_, energy_floor_});
  const double residual = e.boundary_work - e.kinetic_change - e.elastic_change - e.dissipation;
  e.residual = e.scale > 0 ? residual / e.scale : 0.0;
  if (out.records > 0) out.mean_overlap = overlap_sum_ / double(out.records);
  if (sliding_records_ > 0) out.sliding_fraction = sliding_sum_ / double(sliding_records_);

  // The shortest half period, with the Hertz contact time at the largest overlap reached
  // (k_eff ~ h^{1/2}, so t_c ~ h^{-1/4}).
  double t_normal = periods_.t_c;
  if (periods_.hertz && t_normal > 0 && periods_.characteristic_overlap_ratio > 0 &&
      out.max_overlap > periods_.characteristic_overlap_ratio)
    t_normal *= std::pow(periods_.characteristic_overlap_ratio / out.max_overlap, 0.25);
  double shortest = 0;
  out.period_mode = "none";
  auto consider = [&](double t, const char* mode) {
    if (t > 0 && (shortest == 0 || t < shortest)) {
      shortest = t;
      out.period_mode = mode;
    }
  };
  consider(t_normal, "normal");
  consider(periods_.t_tangential, "tangential");
  consider(periods_.t_rolling, "rolling");
  consider(periods_.t_damping, "damping");
  out.steps_per_period = shortest > 0 && periods_.dt > 0 ? shortest / periods_.dt : 0.0;

  namespace lim = diagnostic_limits;
  if (shortest > 0 && out.steps_per_period < lim::min_steps_per_period)
    out.warnings.push_back({"steps_per_period",
                            "only " + number(out.steps_per_period) +
                                " steps per half period of the " + out.period_mode +
                                " mode (limit " + number(lim::min_steps_per_period) +
                                "): results depend on the time step",
                            "/integration/dt_fraction"});
  if (e.steps > 0 && std::abs(e.residual) > lim::max_energy_residual)
    out.warnings.push_back({"energy_balance",
                            "the energy balance misses by " + number(100 * e.residual) +
                                "% of the energy exchanged (limit " +
                                number(100 * lim::max_energy_residual) +
                                "%): the integration is not accurate at this time step",
                            "/integration/dt_fraction"});
  if (out.large_overlap_fraction > lim::max_large_overlap_share)
    out.warnings.push_back(
        {"overlap",
         number(100 * out.large_overlap_fraction) + "% of the contacts of a record overlap by " +
             "more than " + number(lim::large_overlap) + " R_ij (limit " +
             number(100 * lim::max_large_overlap_share) +
             "%): the contacts are soft for this load, the Hertz law is far from its range",
         "/contact/normal/stiffness"});
  if (out.sliding_fraction > lim::max_sliding_fraction)
    out.warnings.push_back(
        {"sliding",
         number(100 * out.sliding_fraction) + "% of the contacts slide on average (limit " +
             number(100 * lim::max_sliding_fraction) +
             "%): each step rebuilds the spring by k_t R_ij |v_t| dt, beyond the gap between "
             "the static and dynamic limits",
         "/integration/dt_fraction"});
  return out;
}

}  // namespace shearcell

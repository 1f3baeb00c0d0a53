#include "shearcell/work_estimate.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "message_number.h"
#include "protocol_constants.h"
#include "time_step.h"

namespace shearcell {
namespace {

// The fallback for relax stages, which end on criteria.
constexpr double kRelaxStepsWhenOpen = 10000;
// Bytes per record: one observables event line (NDJSON) and its HDF5 row.
constexpr double kObservableRecordBytes = 1500;

std::string number(double x) {
  return message_number(x, 3);
}

// The scene's smallest and largest discs, as the time step needs them.
DiscState representative_discs(const Scene& scene, double& count) {
  DiscState d;
  const Particles& p = scene.particles;
  if (p.listed()) {
    auto [lo, hi] = std::minmax_element(p.discs.begin(), p.discs.end(),
                                        [](auto& a, auto& b) { return a.radius < b.radius; });
    auto fastest = std::max_element(p.discs.begin(), p.discs.end(), [](auto& a, auto& b) {
      return std::hypot(a.velocity[0], a.velocity[1]) < std::hypot(b.velocity[0], b.velocity[1]);
    });
    d.add(0, 0, lo->radius, p.density, DiscKind::free);
    d.add(0, 0, hi->radius, p.density, DiscKind::free);
    // The time step only needs the fastest speed among the free discs.
    d.vx[0] = fastest->velocity[0];
    d.vy[0] = fastest->velocity[1];
    count = static_cast<double>(p.discs.size());
    return d;
  }
  if (p.from_packing()) return d;  // radii come from the file
  const double r_min = p.radius.min;
  const double r_max =
      p.radius.distribution == RadiusDistribution::monodisperse ? p.radius.min : p.radius.max;
  d.add(0, 0, r_min, p.density, DiscKind::free);
  d.add(0, 0, r_max, p.density, DiscKind::free);
  count = static_cast<double>(p.count);
  if (scene.boundary.type == BoundaryType::walls) count += 4 * std::sqrt(count) + 8;
  return d;
}

double shear_rate(const Scene& scene, const Stage& st, double mean_diameter) {
  if (st.shear_rate) return std::abs(*st.shear_rate);
  const double sigma = scene.boundary.confining_pressure.value_or(0);
  if (st.inertial_number && sigma > 0 && mean_diameter > 0)
    return std::abs(*st.inertial_number) * std::sqrt(sigma / scene.particles.density) /
           mean_diameter;
  return 0;
}

struct StageWork {
  double steps = 0, strain = 0, time = 0;
  std::string reason;
};

StageWork stage_work(const Scene& scene, const Stage& st, double dt, double t_c,
                     double mean_diameter) {
  StageWork w;
  switch (st.kind) {
    case StageKind::shear: {
      const double rate = shear_rate(scene, st, mean_diameter);
      if (st.steps) {
        w.steps = static_cast<double>(*st.steps);
        w.reason = "steps " + number(w.steps);
      } else if (st.strain && rate > 0 && dt > 0) {
        w.steps = std::abs(*st.strain) / (rate * dt);
        w.reason = "strain " + number(*st.strain) + " at shear rate " + number(rate) + " with dt " +
                   number(dt);
      }
      w.strain = st.strain ? std::abs(*st.strain) : rate * dt * w.steps;
      break;
    }
    case StageKind::run:
      if (st.steps) {
        w.steps = static_cast<double>(*st.steps);
        w.reason = "steps " + number(w.steps);
      } else if (st.time && dt > 0) {
        w.steps = std::abs(*st.time) / dt;
        w.reason = "time " + number(*st.time) + " with dt " + number(dt);
      }
      break;
    case StageKind::relax:
      w.steps = st.steps       ? static_cast<double>(*st.steps)
                : st.max_steps ? static_cast<double>(*st.max_steps)
                               : kRelaxStepsWhenOpen;
      w.reason = "steps " + number(w.steps);
      break;
    case StageKind::compress:
      if (st.max_steps) {
        w.steps = static_cast<double>(*st.max_steps);
      } else if (dt > 0 && t_c > 0) {
        const double target =
            st.solid_fraction.value_or(scene.boundary.solid_fraction.value_or(0.84));
        const double now = std::max(1e-6, scene.particles.initial_solid_fraction);
        const double strain = std::max(0.0, 0.5 * std::log(target / now));
        w.steps = strain / (kCompressionRatePerContactTime / t_c * dt) + 5000;
      }
      w.reason = "about " + number(w.steps) + " compression steps";
      break;
  }
  w.time = w.steps * dt;
  return w;
}

// Outputs an interval asks for over a stage (seconds: unknown before the run, not counted).
double outputs_over(const std::optional<Interval>& every, const StageWork& w) {
  if (!every || every->value <= 0) return 0;
  switch (every->unit) {
    case IntervalUnit::steps:
      return w.steps / every->value;
    case IntervalUnit::strain:
      return w.strain / every->value;
    case IntervalUnit::time:
      return w.time / every->value;
    case IntervalUnit::seconds:
      return 0;
  }
  return 0;
}

double frame_bytes_per_disc(const OutputFields& f) {
  double b = 0;
  b += f.position ? 16 : 0;
  b += f.velocity ? 16 : 0;
  b += f.angle ? 8 : 0;
  b += f.angular_velocity ? 8 : 0;
  b += f.force ? 16 : 0;
  b += f.torque ? 8 : 0;
  b += f.contacts ? 2 * 48 : 0;  // about two contacts per disc: pair, normal, forces
  return b;
}

}  // namespace

WorkEstimate estimate_work(const Scene& scene) {
  WorkEstimate e;
  const DiscState discs = representative_discs(scene, e.disc_count);
  double mean_diameter = 0;
  if (discs.size() == 2) mean_diameter = discs.radius[0] + discs.radius[1];
  double t_c = 0;
  if (scene.integration.dt) {
    e.dt = *scene.integration.dt;
  } else if (discs.size() > 0) {
    const TimeStepChoice choice = choose_time_step(scene, discs);
    if (!choice.failure) {
      e.dt = choice.dt;
      t_c = choice.t_c;
    }
  }
  const Interval observables = scene.output.observables_every.value_or(
      Interval{IntervalUnit::steps, kDefaultObservablesSteps});
  const double per_frame = e.disc_count * frame_bytes_per_disc(scene.output.fields);
  double most_steps = -1, most_bytes = -1;
  for (std::size_t i = 0; i < scene.protocol.size(); ++i) {
    const StageWork w = stage_work(scene, scene.protocol[i], e.dt, t_c, mean_diameter);
    const double bytes = (outputs_over(scene.output.frames_every, w) + 1) * per_frame +
                         (outputs_over(observables, w) + 1) * kObservableRecordBytes;
    e.steps += w.steps;
    e.output_bytes += bytes;
    if (w.steps > most_steps) {
      most_steps = w.steps;
      e.busiest_stage = i;
      e.busiest_stage_reason = w.reason;
    }
    if (bytes > most_bytes) {
      most_bytes = bytes;
      e.largest_output_stage = i;
    }
  }
  // The checkpoint is replaced, not appended: one full state, about 200 bytes per disc.
  if (scene.output.checkpoint_every) e.output_bytes += 200 * e.disc_count;
  return e;
}

}  // namespace shearcell

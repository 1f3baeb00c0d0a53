#include "time_step.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace shearcell {

namespace {

/// The stiffest normal law of the scene and its stages sets the shortest contact time.
NormalLaw stiffest_normal(const Scene& scene) {
  NormalLaw law = scene.contact.normal;
  for (const auto& stage : scene.protocol)
    if (stage.contact && stage.contact->normal.stiffness > law.stiffness)
      law = stage.contact->normal;
  return law;
}

}  // namespace

TimeStepChoice choose_time_step(const Scene& scene, const DiscState& discs) {
  TimeStepChoice choice;
  double r_min = std::numeric_limits<double>::infinity(), r_max = 0, m_min = 0;
  double speed_max = 0;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    if (discs.kind[i] != DiscKind::free) continue;
    if (discs.radius[i] < r_min) {
      r_min = discs.radius[i];
      m_min = discs.mass[i];
    }
    r_max = std::max(r_max, discs.radius[i]);
    speed_max = std::max(speed_max, std::hypot(discs.vx[i], discs.vy[i]));
  }
  const NormalLaw law = stiffest_normal(scene);
  const double m_ij = 0.5 * m_min, r_ij = 0.5 * r_min;
  double k_eff = law.stiffness;
  std::optional<double> overlap = scene.integration.characteristic_overlap;
  if (law.model == NormalModel::hertz) {
    if (!overlap) {
      // h* from k_n sqrt(R_ij) h*^{3/2} = F*, F* from the confining load or the fastest impact.
      double force = 0;
      if (scene.boundary.confining_pressure)
        force = *scene.boundary.confining_pressure * 2 * r_max;
      else if (speed_max > 0)
        force = m_ij * (2 * speed_max) * (2 * speed_max) / r_min;
      if (force > 0) overlap = std::pow(force / (law.stiffness * std::sqrt(r_ij)), 2.0 / 3.0);
    }
    if (overlap) k_eff = 1.5 * law.stiffness * std::sqrt(r_ij * *overlap);
  }
  const bool can_estimate = law.model == NormalModel::linear || overlap.has_value();
  if (can_estimate && discs.size() > 0) choice.t_c = std::numbers::pi * std::sqrt(m_ij / k_eff);

  if (scene.integration.dt) {
    choice.dt = *scene.integration.dt;
    return choice;
  }
  const double fraction = scene.integration.dt_fraction.value_or(0.02);
  if (!can_estimate) {
    choice.failure = Failure{
        "invalid_scene",
        "integration.dt_fraction needs a contact time, but a Hertz contact time needs a "
        "characteristic overlap and this scene has no confining pressure and no moving discs",
        std::nullopt, std::nullopt,
        "give integration.dt, or integration.characteristic_overlap, or a confining pressure"};
    return choice;
  }
  choice.dt = fraction * choice.t_c;
  return choice;
}

}  // namespace shearcell

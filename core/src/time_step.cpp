#include "time_step.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "laws/normal_laws.h"
#include "laws/rolling_spring.h"
#include "laws/tangential_spring.h"
#include "shearcell/scene_rules.h"

namespace shearcell {

namespace {

/// The contact models the run will use: the scene's and every stage override.
std::vector<const ContactModel*> contact_models(const Scene& scene) {
  std::vector<const ContactModel*> models{&scene.contact};
  for (const auto& stage : scene.protocol)
    if (stage.contact) models.push_back(&*stage.contact);
  return models;
}

/// The stiffest normal law of the scene and its stages sets the shortest contact time.
NormalLaw stiffest_normal(const Scene& scene) {
  NormalLaw law = scene.contact.normal;
  for (const ContactModel* model : contact_models(scene))
    if (model->normal.stiffness > law.stiffness) law = model->normal;
  return law;
}

/// The lightest pair: two of the smallest free discs (physics.md), R_ij = R/2, m_ij = m/2.
struct LightestPair {
  double radius = 0, mass = 0;  ///< of one disc
  double r_ij() const { return 0.5 * radius; }
  double m_ij() const { return 0.5 * mass; }
  /// J_ij = (1/J + 1/J)^-1 with J = m R^2 / 2.
  double j_ij() const { return 0.25 * mass * radius * radius; }
};

void shorten(double& period, double candidate) {
  if (candidate > 0 && (period == 0 || candidate < period)) period = candidate;
}

}  // namespace

double ModePeriods::shortest() const {
  double t = 0;
  for (double p : {normal, tangential, rolling, damping}) shorten(t, p);
  return t;
}

const char* ModePeriods::shortest_mode() const {
  const double t = shortest();
  if (t == 0) return "none";
  if (tangential == t) return "tangential";
  if (rolling == t) return "rolling";
  if (damping == t) return "damping";
  return "normal";
}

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
  const LightestPair pair{r_min, m_min};
  const NormalLaw law = stiffest_normal(scene);
  const double m_ij = pair.m_ij(), r_ij = pair.r_ij();
  std::optional<double> overlap = scene.integration.characteristic_overlap;
  // The law's stiffness at the characteristic overlap; none where it needs one and the
  // scene gives no way to estimate it.
  const std::optional<double> k_eff =
      laws::NormalLaws::visit(law.model, [&](auto tag) -> std::optional<double> {
        using Law = decltype(tag);
        const Law normal = Law::from(law);
        if constexpr (Law::stiffness_needs_overlap) {
          if (!overlap) {
            // h* from f_elastic(h*) = F*, F* from the confining load or the fastest impact
            // (the scene rule that the codec's checks share).
            double force = 0;
            switch (hertz_overlap_source(scene, speed_max)) {
              case HertzOverlapSource::confining_pressure:
                force = *scene.boundary.confining_pressure * 2 * r_max;
                break;
              case HertzOverlapSource::impact_speed:
                force = m_ij * (2 * speed_max) * (2 * speed_max) / r_min;
                break;
              case HertzOverlapSource::characteristic_overlap:
              case HertzOverlapSource::none:
                break;
            }
            if (force > 0) overlap = normal.overlap_of_force(force, r_ij);
          }
          if (!overlap) return std::nullopt;
          choice.characteristic_overlap_ratio = *overlap / r_ij;
          return normal.stiffness_at(*overlap, r_ij);
        } else {
          return normal.stiffness_at(0.0, r_ij);
        }
      });
  const bool can_estimate = k_eff.has_value();
  const bool has_discs = m_min > 0;
  if (can_estimate && has_discs) {
    choice.t_c = std::numbers::pi * std::sqrt(m_ij / *k_eff);
    choice.periods.normal = choice.t_c;
  }
  if (has_discs) {
    // The springs do not depend on the overlap: their periods exist even where t_c does not.
    for (const ContactModel* model : contact_models(scene)) {
      if (model->tangential && model->tangential->stiffness > 0)
        shorten(choice.periods.tangential,
                laws::Tangential::half_period(*model->tangential, m_ij, r_ij));
      if (model->rolling && model->rolling->stiffness > 0)
        shorten(choice.periods.rolling,
                laws::Rolling::half_period(*model->rolling, pair.j_ij(), r_ij));
      double rate = model->normal.damping;
      if (model->tangential)
        rate = std::max(rate, laws::Tangential::damping_rate(*model->tangential));
      if (model->rolling)
        rate =
            std::max(rate, laws::Rolling::damping_rate(*model->rolling, m_ij, r_ij, pair.j_ij()));
      if (rate > 0) shorten(choice.periods.damping, std::numbers::pi / rate);
    }
  }

  if (scene.integration.dt) {
    choice.dt = *scene.integration.dt;
    return choice;
  }
  const double fraction = scene.integration.dt_fraction.value_or(kDefaultDtFraction);
  if (!can_estimate) {
    choice.failure = Failure{
        "invalid_scene",
        "integration.dt_fraction needs a contact time, but a Hertz contact time needs a "
        "characteristic overlap and this scene has no confining pressure and no moving discs",
        std::nullopt, std::nullopt,
        "give integration.dt, or integration.characteristic_overlap, or a confining pressure"};
    return choice;
  }
  choice.dt = fraction * choice.periods.shortest();
  return choice;
}

}  // namespace shearcell

#include "shearcell/scene_rules.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>

namespace shearcell {
namespace {

/// Shortest text that reads back as the same double, as the codec writes numbers.
std::string shortest(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

/// The spring blocks of a contact model with their JSON names.
template <class Model, class Visit>
void for_each_spring(Model& model, Visit visit) {
  if (model.tangential) visit("tangential", *model.tangential);
  if (model.rolling) visit("rolling", *model.rolling);
}

class SceneChecker {
 public:
  SceneChecker(const Scene& scene, const SceneLimits& limits,
               const std::vector<std::string>& unread)
      : scene_(scene), limits_(limits), unread_(unread) {}

  std::vector<SceneError> run() {
    check_particle_limits();
    check_springs(scene_.contact, "/contact", nullptr);
    for (std::size_t i = 0; i < scene_.protocol.size(); ++i) {
      const Stage& stage = scene_.protocol[i];
      const std::string at = "/protocol/" + std::to_string(i);
      check_step_limit(stage.steps, at + "/steps");
      check_step_limit(stage.max_steps, at + "/max_steps");
      if (stage.contact) check_springs(*stage.contact, at + "/contact", &scene_.contact);
    }
    check_hertz_time_scale();
    return std::move(errors_);
  }

 private:
  /// A premise the caller could not read: `pointer` is at or under an unread field.
  bool unread(std::string_view pointer) const {
    return std::any_of(unread_.begin(), unread_.end(), [&](const std::string& u) {
      return pointer.starts_with(u) && (pointer.size() == u.size() || pointer[u.size()] == '/');
    });
  }

  void add(std::string pointer, std::string detail, SceneErrorKind kind) {
    errors_.push_back({std::move(pointer), std::move(detail), kind});
  }

  void check_particle_limits() {
    const std::string detail =
        "exceeds the limit max_particles = " + std::to_string(limits_.max_particles);
    const Particles& p = scene_.particles;
    if (p.count > limits_.max_particles) {
      add("/particles/count", detail, SceneErrorKind::particle_limit);
    }
    if (static_cast<std::int64_t>(p.discs.size()) > limits_.max_particles) {
      add("/particles/discs", detail, SceneErrorKind::particle_limit);
    }
  }

  void check_step_limit(const std::optional<std::int64_t>& steps, std::string pointer) {
    if (steps && *steps > limits_.max_steps) {
      add(std::move(pointer), "exceeds the limit max_steps = " + std::to_string(limits_.max_steps),
          SceneErrorKind::step_limit);
    }
  }

  /// physics.md: mu_d > mu_s would break the saturation bound of the rotation threshold.
  /// A stage's block inherited unchanged from the scene is checked once, at the scene's.
  void check_springs(const ContactModel& model, const std::string& at,
                     const ContactModel* inherited_from) {
    for_each_spring(model, [&](const char* name, const SpringLaw& law) {
      if (inherited_from) {
        const auto& parent = std::string_view(name) == "tangential" ? inherited_from->tangential
                                                                    : inherited_from->rolling;
        if (parent == law) return;
      }
      const std::string block = at + "/" + name;
      if (law.mu_dynamic && *law.mu_dynamic > law.mu_static && !unread(block + "/mu_static")) {
        add(block + "/mu_dynamic",
            "must be <= mu_static (" + shortest(law.mu_static) + "), got " +
                shortest(*law.mu_dynamic),
            SceneErrorKind::invalid);
      }
    });
  }

  /// A dt_fraction of a Hertz contact time needs h* (hertz_overlap_source); a packing's
  /// velocities are unknown until it is read, so the engine reports that case at setup.
  void check_hertz_time_scale() {
    const Particles& p = scene_.particles;
    if (scene_.integration.dt || p.from_packing() || unread("/particles") ||
        unread("/boundary/type") || unread("/boundary/confining_pressure") ||
        unread("/integration/dt")) {
      return;
    }
    bool any_hertz = scene_.contact.normal.model == NormalModel::hertz;
    for (const Stage& stage : scene_.protocol) {
      if (stage.contact && stage.contact->normal.model == NormalModel::hertz) any_hertz = true;
    }
    double max_speed = 0;
    for (const ListedDisc& d : p.discs) {
      max_speed = std::max(max_speed, std::hypot(d.velocity[0], d.velocity[1]));
    }
    if (!any_hertz || hertz_overlap_source(scene_, max_speed) != HertzOverlapSource::none) return;
    // At the dt_fraction that asks for t_c, when the scene gives one (even unreadable).
    const bool given = scene_.integration.dt_fraction || unread("/integration/dt_fraction");
    add(given ? "/integration/dt_fraction" : "/integration",
        "dt_fraction of a hertz contact time needs a force scale: give "
        "boundary.confining_pressure, integration.characteristic_overlap, moving "
        "discs, or an absolute dt",
        SceneErrorKind::invalid);
  }

  const Scene& scene_;
  const SceneLimits& limits_;
  const std::vector<std::string>& unread_;
  std::vector<SceneError> errors_;
};

}  // namespace

const char* to_string(SceneErrorKind kind) {
  switch (kind) {
    case SceneErrorKind::invalid:
      return "invalid";
    case SceneErrorKind::particle_limit:
      return "particle_limit";
    case SceneErrorKind::step_limit:
      return "step_limit";
  }
  return "?";
}

std::optional<double> preset_dt_fraction(Preset preset) {
  switch (preset) {
    case Preset::fast:
      return 0.05;
    case Preset::balanced:
      return 0.02;
    case Preset::accurate:
      return 0.005;
    case Preset::none:
      return std::nullopt;
  }
  return std::nullopt;
}

double dynamic_friction(const SpringLaw& law) {
  return law.mu_dynamic.value_or(kMuDynamicOverStatic * law.mu_static);
}

HertzOverlapSource hertz_overlap_source(const Scene& scene, double max_speed) {
  if (scene.integration.characteristic_overlap) return HertzOverlapSource::characteristic_overlap;
  if (scene.boundary.confining_pressure) return HertzOverlapSource::confining_pressure;
  if (max_speed > 0) return HertzOverlapSource::impact_speed;
  return HertzOverlapSource::none;
}

void resolve_defaults(Scene& scene, const SceneLimits& limits) {
  const auto resolve_springs = [](ContactModel& model) {
    for_each_spring(model,
                    [](const char*, SpringLaw& law) { law.mu_dynamic = dynamic_friction(law); });
  };
  resolve_springs(scene.contact);
  Integration& integration = scene.integration;
  // An explicit dt or dt_fraction wins over the preset's dt_fraction.
  if (!integration.dt && !integration.dt_fraction) {
    integration.dt_fraction = preset_dt_fraction(integration.preset).value_or(kDefaultDtFraction);
  }
  const std::int64_t default_max_steps = std::min(kDefaultMaxSteps, limits.max_steps);
  for (Stage& stage : scene.protocol) {
    if (stage.contact) resolve_springs(*stage.contact);
    const bool bounded_by_steps = stage.kind == StageKind::relax && stage.steps;
    const bool may_run_long = stage.kind == StageKind::compress || stage.kind == StageKind::relax;
    if (may_run_long && !bounded_by_steps && !stage.max_steps) {
      stage.max_steps = default_max_steps;
    }
  }
}

std::vector<SceneError> validate(const Scene& scene, const SceneLimits& limits,
                                 const std::vector<std::string>& unread) {
  return SceneChecker(scene, limits, unread).run();
}

}  // namespace shearcell

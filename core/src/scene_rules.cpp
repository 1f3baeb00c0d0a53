#include "shearcell/scene_rules.h"

#include <algorithm>
#include <cmath>

namespace shearcell {
namespace {

/// The spring blocks of a contact model.
template <class Model, class Visit>
void for_each_spring(Model& model, Visit visit) {
  if (model.tangential) visit(*model.tangential);
  if (model.rolling) visit(*model.rolling);
}

}  // namespace

const char* to_string(StageField field) {
  switch (field) {
    case StageField::until:
      return "until";
    case StageField::solid_fraction:
      return "solid_fraction";
    case StageField::max_steps:
      return "max_steps";
    case StageField::inertial_number:
      return "inertial_number";
    case StageField::shear_rate:
      return "shear_rate";
    case StageField::strain:
      return "strain";
    case StageField::steps:
      return "steps";
    case StageField::time:
      return "time";
  }
  return "?";
}

bool stage_takes(StageKind kind, StageField field) {
  using enum StageField;
  switch (kind) {
    case StageKind::compress:
      return field == until || field == solid_fraction || field == max_steps;
    case StageKind::relax:
      return field == until || field == max_steps || field == steps;
    case StageKind::shear:
      return field == until || field == inertial_number || field == shear_rate || field == strain ||
             field == steps;
    case StageKind::run:
      return field == steps || field == time;
  }
  return false;
}

const char* to_string(BoundaryField field) {
  switch (field) {
    case BoundaryField::solid_fraction:
      return "solid_fraction";
    case BoundaryField::box:
      return "box";
    case BoundaryField::barostat:
      return "barostat";
    case BoundaryField::aspect_ratio:
      return "aspect_ratio";
    case BoundaryField::wall_disc_radius:
      return "wall_disc_radius";
    case BoundaryField::wall_mass:
      return "wall_mass";
    case BoundaryField::wall_discs:
      return "wall_discs";
  }
  return "?";
}

std::optional<std::string> boundary_refusal(BoundaryType type, BoundaryField field) {
  using enum BoundaryField;
  const bool wall_field = field == aspect_ratio || field == wall_disc_radius ||
                          field == wall_mass || field == wall_discs;
  if (type == BoundaryType::walls) {
    switch (field) {
      case solid_fraction:
        return "with walls: the top wall is pressure controlled";
      case box:
        return "with walls: the cell is built around the generated discs";
      case barostat:
        return "with walls: the top wall is the barostat (wall_mass)";
      default:
        return std::nullopt;
    }
  }
  if (wall_field) return "without walls";
  if (type == BoundaryType::periodic && field == barostat) {
    return "with a periodic boundary (only lees_edwards has one)";
  }
  return std::nullopt;
}

const char* to_string(OutputInterval which) {
  switch (which) {
    case OutputInterval::observables_every:
      return "observables_every";
    case OutputInterval::frames_every:
      return "frames_every";
    case OutputInterval::checkpoint_every:
      return "checkpoint_every";
  }
  return "?";
}

const std::vector<IntervalUnit>& interval_units(OutputInterval which) {
  using enum IntervalUnit;
  static const std::vector<IntervalUnit> records{strain, steps, time};
  static const std::vector<IntervalUnit> checkpoints{steps, strain, seconds};
  return which == OutputInterval::checkpoint_every ? checkpoints : records;
}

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
    for_each_spring(model, [](SpringLaw& law) { law.mu_dynamic = dynamic_friction(law); });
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

}  // namespace shearcell

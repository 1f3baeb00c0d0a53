// The scene's rules, for every scene whether read from JSON or built in C++: the defaults
// its unset fields take (resolve_defaults) and the physics checks it must pass (validate).
// The JSON codec (core/json) checks syntax and types only and then calls these, so a
// scene built in code gets the same values and the same errors as the same scene in JSON.
// Errors point into the scene's JSON form (RFC 6901), whose names mirror the struct's.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/scene.h"

namespace shearcell {

/// The service's (or a user's) limits on the size of one scene.
struct SceneLimits {
  std::int64_t max_particles = 1'000'000;
  std::int64_t max_steps = 1'000'000'000;  ///< per stage, where the stage says steps
};

/// What kind of rule an error breaks: a limit is configuration, not a scene mistake, and
/// the service names it in its own problem type (limit-exceeded).
enum class SceneErrorKind {
  invalid,         ///< a value or a combination the rules reject
  particle_limit,  ///< more discs than SceneLimits::max_particles
  step_limit,      ///< a stage's steps or max_steps beyond SceneLimits::max_steps
};
const char* to_string(SceneErrorKind kind);

/// One problem of a scene: where (JSON Pointer into the scene document, "" for the whole
/// document), what (e.g. "must be > 0"), and which kind of rule.
struct SceneError {
  std::string pointer;
  std::string detail;
  SceneErrorKind kind = SceneErrorKind::invalid;
};

/// physics.md, tangential step 5: mu_d = 0.8 mu_s unless given.
inline constexpr double kMuDynamicOverStatic = 0.8;
/// compress and relax stages without steps stop (and fail) after this many steps, or the
/// limit's max_steps if smaller.
inline constexpr std::int64_t kDefaultMaxSteps = 2'000'000;
/// dt as a fraction of the shortest contact period when neither dt, dt_fraction nor a
/// preset is given.
inline constexpr double kDefaultDtFraction = 0.02;

/// The preset's dt_fraction (fast 0.05, balanced 0.02, accurate 0.005); none: nullopt.
std::optional<double> preset_dt_fraction(Preset preset);

/// The kinetic friction of a spring law: mu_dynamic, or its default 0.8 mu_static.
double dynamic_friction(const SpringLaw& law);

/// physics.md "Time step": a Hertz contact time needs the characteristic overlap h*,
/// given, or from the force scale F* of the confining load or of the fastest impact.
enum class HertzOverlapSource { characteristic_overlap, confining_pressure, impact_speed, none };
/// Where h* comes from for this scene, whose fastest free disc moves at max_speed.
HertzOverlapSource hertz_overlap_source(const Scene& scene, double max_speed);

/// The fields of a stage (scene.md) and the kinds that take them: a field of another kind
/// is refused ("not allowed in a 'run' stage"). The codec admits a stage's JSON keys by
/// this table; validate refuses a value set in a field its kind does not take.
enum class StageField {
  until,
  solid_fraction,
  max_steps,
  inertial_number,
  shear_rate,
  strain,
  steps,
  time
};
inline constexpr std::array kStageFields{StageField::until,      StageField::solid_fraction,
                                         StageField::max_steps,  StageField::inertial_number,
                                         StageField::shear_rate, StageField::strain,
                                         StageField::steps,      StageField::time};
static_assert(kStageFields.size() == static_cast<std::size_t>(StageField::time) + 1);
const char* to_string(StageField field);
bool stage_takes(StageKind kind, StageField field);

/// The boundary's type-specific fields and why a type refuses one (the text after
/// "not allowed "), or nullopt when the type takes it. Used like stage_takes.
enum class BoundaryField {
  solid_fraction,
  box,
  barostat,
  aspect_ratio,
  wall_disc_radius,
  wall_mass,
  wall_discs
};
inline constexpr std::array kBoundaryFields{
    BoundaryField::solid_fraction,   BoundaryField::box,
    BoundaryField::barostat,         BoundaryField::aspect_ratio,
    BoundaryField::wall_disc_radius, BoundaryField::wall_mass,
    BoundaryField::wall_discs};
static_assert(kBoundaryFields.size() == static_cast<std::size_t>(BoundaryField::wall_discs) + 1);
const char* to_string(BoundaryField field);
std::optional<std::string> boundary_refusal(BoundaryType type, BoundaryField field);

/// The output intervals (scene.md) and the units each takes: records and frames follow the
/// run's strain, steps or time; checkpoints its steps, strain or wall-clock seconds.
enum class OutputInterval { observables_every, frames_every, checkpoint_every };
inline constexpr std::array kOutputIntervals{OutputInterval::observables_every,
                                             OutputInterval::frames_every,
                                             OutputInterval::checkpoint_every};
static_assert(kOutputIntervals.size() ==
              static_cast<std::size_t>(OutputInterval::checkpoint_every) + 1);
const char* to_string(OutputInterval which);
const std::vector<IntervalUnit>& interval_units(OutputInterval which);

/// Writes every default into the scene: mu_dynamic of each spring law, dt_fraction from
/// the preset (or kDefaultDtFraction) when neither dt nor dt_fraction is given, max_steps of
/// compress stages and of relax stages without steps. Idempotent.
void resolve_defaults(Scene& scene, const SceneLimits& limits = {});

/// Every rule the scene breaks, in no particular order (the codec sorts by pointer): the
/// particle form and radii, listed discs inside their box, the boundary's controls and
/// type-specific fields, each stage's fields, ends and targets, dt or dt_fraction, the
/// output intervals' units, mu_d <= mu_s, the Hertz time scale and the limits.
/// `unread` lists pointers of fields the caller found in its document but could not read
/// (the codec's type errors): rules whose premises lie at or under one of them are not
/// checked, since they would only repeat that error. Accepts a scene before or after
/// resolve_defaults.
std::vector<SceneError> validate(const Scene& scene, const SceneLimits& limits = {},
                                 const std::vector<std::string>& unread = {});

}  // namespace shearcell

// A scene built in C++ and passed through the core's resolve_defaults gets exactly what the
// JSON route gives the same scene (the codec reads, then applies the same rules), and the
// core's validate reports the codec's rule errors with their kind.
#include <gtest/gtest.h>

#include <algorithm>

#include "scene_equality.h"
#include "scene_fixtures.h"
#include "shearcell/scene_rules.h"

namespace shearcell::json::testing {
namespace {

/// The JSON below, field by field, leaving out what it leaves out.
Scene built_in_code() {
  Scene s;
  s.name = "defaults";
  s.particles.count = 64;
  s.particles.radius = {RadiusDistribution::uniform_mass, 0.25, 1.0};
  s.contact.normal = {NormalModel::hertz, 1e4, 50};
  s.contact.tangential = SpringLaw{8e3, 25, 0.4, std::nullopt};
  s.contact.rolling = SpringLaw{2e3, 10, 0.1, std::nullopt};
  s.boundary.type = BoundaryType::walls;
  s.boundary.confining_pressure = 1.0;
  Stage compress;
  compress.kind = StageKind::compress;
  compress.until.kinetic_energy_per_disc = 1e-9;
  Stage relax;
  relax.kind = StageKind::relax;
  relax.until.kinetic_energy_per_disc = 1e-9;
  Stage shear;
  shear.kind = StageKind::shear;
  shear.inertial_number = 1e-3;
  shear.strain = 1.0;
  shear.contact = s.contact;
  shear.contact->tangential = SpringLaw{1e4, 0, 0.5, std::nullopt};
  s.protocol = {compress, relax, shear};
  s.integration.preset = Preset::accurate;
  return s;
}

/// walls_scene() without the values the rules default.
nlohmann::json same_in_json() {
  nlohmann::json doc = walls_scene();
  doc["name"] = "defaults";
  doc["contact"]["tangential"].erase("mu_dynamic");
  doc["contact"]["rolling"].erase("mu_dynamic");
  doc["contact"].erase("rotation_threshold");
  const nlohmann::json relax = {{"stage", "relax"}, {"until", {{"kinetic_energy_per_disc", 1e-9}}}};
  doc["protocol"].insert(doc["protocol"].begin() + 1, relax);
  doc["protocol"][2]["contact"] = {{"tangential", {{"stiffness", 1e4}, {"mu_static", 0.5}}}};
  doc["integration"] = {{"preset", "accurate"}};
  return doc;
}

TEST(SceneRules, CodeBuiltSceneGetsTheJsonRoutesDefaults) {
  const SceneLimits limits{1000, 1'000'000};
  Scene built = built_in_code();
  resolve_defaults(built, limits);
  const ParsedScene parsed = parse_scene(same_in_json(), limits);
  ASSERT_TRUE(parsed.scene) << describe(parsed.errors);
  EXPECT_EQ(first_difference(built, *parsed.scene), "");
  // The values themselves, so that the test fails if both routes lost a rule.
  EXPECT_DOUBLE_EQ(built.contact.tangential->mu_dynamic.value(), 0.8 * 0.4);
  EXPECT_DOUBLE_EQ(built.contact.rolling->mu_dynamic.value(), 0.8 * 0.1);
  EXPECT_DOUBLE_EQ(built.protocol[2].contact->tangential->mu_dynamic.value(), 0.8 * 0.5);
  EXPECT_EQ(built.integration.dt_fraction, 0.005);    // the accurate preset
  EXPECT_EQ(built.protocol[0].max_steps, 1'000'000);  // 2e6, capped by the limit
  EXPECT_EQ(built.protocol[1].max_steps, 1'000'000);
  EXPECT_FALSE(built.protocol[2].max_steps);
  EXPECT_TRUE(validate(built, limits).empty());
}

TEST(SceneRules, ResolveDefaultsKeepsWhatIsGivenAndIsIdempotent) {
  Scene s = built_in_code();
  s.contact.tangential->mu_dynamic = 0.1;
  s.integration.dt = 1e-4;
  s.protocol[1].steps = 10;
  resolve_defaults(s);
  EXPECT_EQ(s.contact.tangential->mu_dynamic, 0.1);
  EXPECT_FALSE(s.integration.dt_fraction) << "an absolute dt wins over the preset";
  EXPECT_FALSE(s.protocol[1].max_steps) << "a relax stage with steps ends after them";
  EXPECT_EQ(s.protocol[0].max_steps, kDefaultMaxSteps);
  Scene again = s;
  resolve_defaults(again);
  EXPECT_EQ(first_difference(s, again), "");
}

TEST(SceneRules, ValidateGivesPointerKindAndDetailAsTheCodecReportsThem) {
  const SceneLimits limits{50, 1000};
  Scene s = built_in_code();            // 64 discs: over 50
  s.contact.rolling->mu_dynamic = 0.2;  // > mu_static 0.1
  s.protocol[2].strain.reset();
  s.protocol[2].steps = 5000;  // over 1000
  std::vector<SceneError> errors = validate(s, limits);
  ASSERT_EQ(errors.size(), 3u);
  const auto find = [&](const std::string& pointer) {
    for (const SceneError& e : errors)
      if (e.pointer == pointer) return e;
    ADD_FAILURE() << "no error at " << pointer;
    return SceneError{};
  };
  const SceneError count = find("/particles/count");
  EXPECT_EQ(count.kind, SceneErrorKind::particle_limit);
  EXPECT_EQ(count.detail, "exceeds the limit max_particles = 50");
  const SceneError mu = find("/contact/rolling/mu_dynamic");
  EXPECT_EQ(mu.kind, SceneErrorKind::invalid);
  EXPECT_EQ(mu.detail, "must be <= mu_static (0.1), got 0.2");
  const SceneError steps = find("/protocol/2/steps");
  EXPECT_EQ(steps.kind, SceneErrorKind::step_limit);
  EXPECT_EQ(steps.detail, "exceeds the limit max_steps = 1000");

  // The same scene in JSON: the codec reports these errors, same pointer, kind and detail.
  nlohmann::json doc = same_in_json();
  doc["contact"]["rolling"]["mu_dynamic"] = 0.2;
  doc["protocol"][2].erase("strain");
  doc["protocol"][2]["steps"] = 5000;
  const std::vector<FieldError> parsed = errors_of(doc, limits);
  for (const SceneError& e : errors) {
    const bool found = std::any_of(parsed.begin(), parsed.end(), [&](const FieldError& p) {
      return p.pointer == e.pointer && p.kind == e.kind && p.detail == e.detail;
    });
    EXPECT_TRUE(found) << e.pointer << " not reported alike by the codec: " << describe(parsed);
  }
}

/// The error at `pointer`, or a failure.
SceneError error_at(const std::vector<SceneError>& errors, const std::string& pointer) {
  for (const SceneError& e : errors)
    if (e.pointer == pointer) return e;
  std::string all;
  for (const SceneError& e : errors) all += e.pointer + ": " + e.detail + "\n";
  ADD_FAILURE() << "no error at " << pointer << "; got:\n" << all;
  return SceneError{};
}

// The shape rules on values live in the core: a scene built in C++ that breaks them is
// refused by validate at the pointer the JSON route reports, with the same detail.
TEST(SceneRules, CodeBuiltSceneBreakingAShapeRuleIsRefusedWhereJsonIs) {
  Scene s = built_in_code();
  s.particles.radius.max = 0.2;    // < min 0.25
  s.boundary.box = Vec2{10, 10};   // walls build their own cell
  s.protocol[0].time = 5.0;        // a run stage's field in a compress stage
  s.protocol[1].until = {};        // a relax stage with no end
  s.protocol[2].shear_rate = 0.1;  // and its inertial_number
  s.integration.dt = 1e-4;         // and its dt_fraction
  s.integration.dt_fraction = 0.01;
  s.output.checkpoint_every = Interval{IntervalUnit::time, 1.0};  // checkpoints take no time
  const std::vector<SceneError> errors = validate(s);
  EXPECT_EQ(errors.size(), 7u);
  EXPECT_EQ(error_at(errors, "/particles/radius/max").detail, "must be >= min (0.25), got 0.2");
  EXPECT_EQ(error_at(errors, "/boundary/box").detail,
            "not allowed with walls: the cell is built around the generated discs");
  EXPECT_EQ(error_at(errors, "/protocol/0/time").detail, "not allowed in a 'compress' stage");
  EXPECT_EQ(error_at(errors, "/protocol/1").detail, "a relax stage needs until, steps, or both");
  EXPECT_EQ(error_at(errors, "/protocol/2/shear_rate").detail,
            "give inertial_number or shear_rate, not both");
  EXPECT_EQ(error_at(errors, "/integration/dt_fraction").detail,
            "give dt or dt_fraction, not both");
  EXPECT_EQ(error_at(errors, "/output/checkpoint_every/time").detail,
            "not allowed: checkpoint_every takes one of steps, strain, seconds");
  for (const SceneError& e : errors) EXPECT_EQ(e.kind, SceneErrorKind::invalid) << e.pointer;

  // The same mistakes in JSON (those JSON can spell) are reported alike.
  nlohmann::json doc = same_in_json();
  doc["particles"]["radius"]["max"] = 0.2;
  doc["boundary"]["box"] = {10, 10};
  doc["protocol"][0]["time"] = 5.0;
  doc["protocol"][1].erase("until");
  doc["protocol"][2]["shear_rate"] = 0.1;
  doc["integration"] = {{"dt", 1e-4}, {"dt_fraction", 0.01}};
  const std::vector<FieldError> parsed = errors_of(doc);
  for (const SceneError& e : errors) {
    if (e.pointer.starts_with("/output")) continue;  // a unit the codec does not even read
    const bool found = std::any_of(parsed.begin(), parsed.end(), [&](const FieldError& p) {
      return p.pointer == e.pointer && p.detail == e.detail;
    });
    EXPECT_TRUE(found) << e.pointer << " not reported alike by the codec: " << describe(parsed);
  }
  EXPECT_EQ(parsed.size(), errors.size() - 1) << describe(parsed);
}

// JSON cannot spell mu_star_error without a critical_state the codec accepts (it refuses
// the until first); a scene built in code can, and validate names the field.
TEST(SceneRules, CodeBuiltMuStarErrorNeedsTheCriticalStateAndAShearStage) {
  Scene s = built_in_code();
  s.protocol[2].until.mu_star_error = 0.05;  // the shear stage, critical_state left false
  s.protocol[0].until.mu_star_error = 0.05;  // a compress stage
  const std::vector<SceneError> errors = validate(s);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(error_at(errors, "/protocol/2/until/mu_star_error").detail,
            "needs critical_state: true (the error bar is mu*'s over the critical-state window)");
  EXPECT_EQ(error_at(errors, "/protocol/0/until/mu_star_error").detail,
            "not allowed outside a shear stage");
  s.protocol[2].until.critical_state = true;
  s.protocol[0].until.mu_star_error.reset();
  EXPECT_TRUE(validate(s).empty());
}

TEST(SceneRules, CodeBuiltListedDiscsAndPeriodicBoundary) {
  Scene s;
  s.contact.normal = {NormalModel::linear, 1e4, 0};
  s.particles.discs = {
      {{1, 1}, 0.5, {0, 0}, 0}, {{1, 1}, 0.5, {0, 0}, 0}, {{12, 1}, 0.5, {0, 0}, 0}};
  s.boundary.type = BoundaryType::periodic;
  s.boundary.box = Vec2{10, 10};
  s.boundary.solid_fraction = 0.5;  // a second control
  Stage shear;
  shear.kind = StageKind::shear;
  shear.shear_rate = 0.1;
  shear.steps = 10;
  s.protocol = {shear};
  s.output.frames_every = Interval{IntervalUnit::strain, 0.1};
  std::vector<SceneError> errors = validate(s);
  EXPECT_EQ(error_at(errors, "/boundary").detail,
            "give exactly one of confining_pressure, solid_fraction and box");
  EXPECT_NE(error_at(errors, "/particles/discs/1/position").detail.find("same centre as disc 0"),
            std::string::npos);
  EXPECT_EQ(error_at(errors, "/particles/discs/2/position").detail,
            "lies outside the box [0, 10) x [0, 10)");
  EXPECT_EQ(error_at(errors, "/protocol/0/stage").detail,
            "a shear stage needs a lees_edwards or walls boundary, not periodic");
  EXPECT_EQ(errors.size(), 4u);
  s.protocol[0].kind = StageKind::run;  // the strain interval then has no shear
  s.protocol[0].shear_rate.reset();
  errors = validate(s);
  EXPECT_EQ(error_at(errors, "/output/frames_every/strain").detail,
            "a strain interval needs a shear stage in the protocol");
  s.particles.count = 5;  // two forms
  EXPECT_NE(error_at(validate(s), "/particles").detail.find("give exactly one form"),
            std::string::npos);
}

TEST(SceneRules, HertzTimeScaleRuleIsTheEnginesSource) {
  Scene s = built_in_code();
  s.boundary.type = BoundaryType::lees_edwards;
  s.boundary.confining_pressure.reset();
  s.boundary.solid_fraction = 0.8;
  s.protocol.resize(1);
  s.protocol[0].until = {};
  EXPECT_EQ(hertz_overlap_source(s, 0), HertzOverlapSource::none);
  std::vector<SceneError> errors = validate(s);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/integration");
  EXPECT_NE(errors[0].detail.find("needs a force scale"), std::string::npos);
  s.integration.dt_fraction = 0.01;
  EXPECT_EQ(validate(s)[0].pointer, "/integration/dt_fraction");
  EXPECT_EQ(hertz_overlap_source(s, 2.0), HertzOverlapSource::impact_speed);
  s.integration.characteristic_overlap = 1e-3;
  EXPECT_EQ(hertz_overlap_source(s, 0), HertzOverlapSource::characteristic_overlap);
  EXPECT_TRUE(validate(s).empty());
}

}  // namespace
}  // namespace shearcell::json::testing

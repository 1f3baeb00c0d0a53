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

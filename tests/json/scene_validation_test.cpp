// Each validation rule of the scene, asserted by the exact pointer it reports.
#include <gtest/gtest.h>

#include <string>

#include "scene_fixtures.h"

namespace shearcell::json::testing {
namespace {

using nlohmann::json;

// --- document -------------------------------------------------------------------------

TEST(SceneDocument, ValidFixturesParseWithoutErrors) {
  EXPECT_TRUE(errors_of(walls_scene()).empty()) << describe(errors_of(walls_scene()));
  EXPECT_TRUE(errors_of(listed_scene()).empty()) << describe(errors_of(listed_scene()));
  EXPECT_TRUE(errors_of(packing_scene()).empty()) << describe(errors_of(packing_scene()));
}

TEST(SceneDocument, MalformedJsonIsOneErrorWithTheBytePosition) {
  const auto parsed = parse_scene(std::string(R"({"name": "x",, })"));
  ASSERT_EQ(parsed.errors.size(), 1u) << describe(parsed.errors);
  EXPECT_EQ(parsed.errors[0].pointer, "");
  EXPECT_NE(parsed.errors[0].detail.find("malformed JSON at byte 14"), std::string::npos)
      << parsed.errors[0].detail;
  EXPECT_FALSE(parsed.scene.has_value());
}

TEST(SceneDocument, EmptyTextAndNumberOverflowAreMalformed) {
  for (const std::string text : {"", R"({"seed": 1e400})", "[1, 2"}) {
    const auto parsed = parse_scene(text);
    ASSERT_EQ(parsed.errors.size(), 1u) << text;
    EXPECT_EQ(parsed.errors[0].pointer, "");
    EXPECT_NE(parsed.errors[0].detail.find("malformed JSON"), std::string::npos);
  }
}

TEST(SceneDocument, TextOfAValidSceneParses) {
  const auto parsed = parse_scene(walls_scene().dump());
  EXPECT_TRUE(parsed.errors.empty()) << describe(parsed.errors);
  ASSERT_TRUE(parsed.scene.has_value());
  EXPECT_EQ(parsed.scene->name, "walls");
}

TEST(SceneDocument, RootMustBeAnObject) {
  const auto errors = errors_of(json::array({1, 2}));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_TRUE(has_error(errors, "", "expected an object, got an array"));
}

TEST(SceneDocument, MissingBlocksAreRequired) {
  const auto errors = errors_of(json::object());
  EXPECT_TRUE(has_error(errors, "/particles", "required"));
  EXPECT_TRUE(has_error(errors, "/contact", "required"));
  EXPECT_TRUE(has_error(errors, "/boundary", "required"));
  EXPECT_TRUE(has_error(errors, "/protocol", "required"));
}

TEST(SceneDocument, OneBadLeafIsOneError) {
  // A rule on an object whose field failed to parse must not judge that field's default:
  // radius.min -1 used to add "max must be >= min (0.25)", an unreadable until "a compress
  // stage needs an end".
  const std::vector<std::pair<std::string, json>> leaves = {
      {"/particles/radius/min", -1},
      {"/particles/radius/max", "big"},
      {"/protocol/0/until/kinetic_energy_per_disc", -1},
      {"/protocol/1/strain", -2},
      {"/boundary/confining_pressure", -1},
      {"/contact/normal/stiffness", "stiff"},
      {"/contact/tangential/mu_static", -0.4},
  };
  for (const auto& [pointer, value] : leaves) {
    json doc = walls_scene();
    ASSERT_TRUE(doc.contains(json::json_pointer(pointer))) << pointer;
    doc[json::json_pointer(pointer)] = value;
    const auto errors = errors_of(doc);
    ASSERT_EQ(errors.size(), 1u) << pointer << ": " << describe(errors);
    EXPECT_EQ(errors[0].pointer, pointer) << describe(errors);
  }
  // max 0.2 is fine for the min the user meant; compared with the default min 0.25 it
  // would read as a second error.
  json doc = walls_scene();
  doc["particles"]["radius"]["min"] = -1;
  doc["particles"]["radius"]["max"] = 0.2;
  const auto errors = errors_of(doc);
  ASSERT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_EQ(errors[0].pointer, "/particles/radius/min");
}

TEST(SceneDocument, CriticalStateOutsideAShearStageIsOneErrorThatSaysSo) {
  for (const json& value : {json(true), json(false)}) {
    json doc = walls_scene();
    doc["protocol"][0]["until"] = {{"critical_state", value}};
    const auto errors = errors_of(doc);
    ASSERT_EQ(errors.size(), 1u) << describe(errors);
    EXPECT_TRUE(
        has_error(errors, "/protocol/0/until/critical_state", "not allowed outside a shear stage"))
        << describe(errors);
  }
}

TEST(SceneDocument, UnknownTopLevelFieldSuggestsTheKnownName) {
  auto doc = walls_scene();
  doc["partciles"] = doc["particles"];
  doc.erase("particles");
  const auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/partciles", "unknown field; did you mean 'particles'?"));
  EXPECT_TRUE(has_error(errors, "/particles", "required"));
}

TEST(SceneDocument, UnknownFieldWithoutNearNameListsTheKnownOnes) {
  auto doc = walls_scene();
  doc["contact"]["normal"]["zzzzzz"] = 1;
  EXPECT_TRUE(has_error(errors_of(doc), "/contact/normal/zzzzzz",
                        "unknown field (expected one of: model, stiffness, damping)"));
}

TEST(SceneDocument, PrefixOfAKnownNameIsSuggested) {
  auto doc = walls_scene();
  doc["boundary"]["conf"] = 1.0;
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/conf", "did you mean 'confining_pressure'?"));
}

TEST(SceneDocument, PointerEscapesSlashAndTilde) {
  auto doc = walls_scene();
  doc["output"] = {{"a/b~c", 1}};
  EXPECT_TRUE(has_error(errors_of(doc), "/output/a~1b~0c", "unknown field"));
}

TEST(SceneDocument, NameAndSeed) {
  auto doc = walls_scene();
  doc.erase("name");
  const Scene defaults = scene_of(doc);
  EXPECT_EQ(defaults.name, "");
  EXPECT_EQ(defaults.seed, 1u);

  doc["seed"] = 18446744073709551615ull;
  EXPECT_EQ(scene_of(doc).seed, 18446744073709551615ull);
  doc["seed"] = -1;
  EXPECT_TRUE(has_error(errors_of(doc), "/seed", "must be a non-negative integer"));
  doc["seed"] = 1.5;
  EXPECT_TRUE(has_error(errors_of(doc), "/seed", "expected a non-negative integer"));
  doc["seed"] = 3;
  doc["name"] = 12;
  EXPECT_TRUE(has_error(errors_of(doc), "/name", "expected a string, got a number (12)"));
}

TEST(SceneDocument, EveryProblemIsReportedAtOnceInDocumentOrder) {
  auto doc = walls_scene();
  doc["particles"]["count"] = -5;
  doc["contact"]["normal"]["stiffness"] = "stiff";
  doc["contact"]["tangential"]["mu_dynamic"] = 0.9;
  doc["protocol"][1]["strain"] = 0;
  doc["boundary"]["typo"] = true;
  const auto errors = errors_of(doc);
  EXPECT_EQ(errors.size(), 5u) << describe(errors);
  EXPECT_TRUE(has_error(errors, "/particles/count", "must be an integer >= 1, got -5"));
  EXPECT_TRUE(
      has_error(errors, "/contact/normal/stiffness", "expected a number, got a string ('stiff')"));
  EXPECT_TRUE(has_error(errors, "/contact/tangential/mu_dynamic", "must be <= mu_static (0.4)"));
  EXPECT_TRUE(has_error(errors, "/protocol/1/strain", "must be > 0, got 0"));
  EXPECT_TRUE(has_error(errors, "/boundary/typo", "unknown field; did you mean 'type'?"));
  ASSERT_EQ(errors.size(), 5u);
  EXPECT_EQ(errors[0].pointer, "/boundary/typo");
  EXPECT_EQ(errors[4].pointer, "/protocol/1/strain");
}

TEST(SceneDocument, ArrayIndicesSortNumerically) {
  auto doc = walls_scene();
  json protocol = json::array();
  for (int i = 0; i < 11; ++i) protocol.push_back({{"stage", "run"}, {"steps", 0}});
  doc["protocol"] = protocol;
  const auto errors = errors_of(doc);
  ASSERT_EQ(errors.size(), 11u) << describe(errors);
  EXPECT_EQ(errors[2].pointer, "/protocol/2/steps");
  EXPECT_EQ(errors[10].pointer, "/protocol/10/steps");
}

TEST(SceneDocument, DeeplyNestedValueIsATypeErrorNotACrash) {
  std::string text = R"({"name": )" + std::string(20000, '[') + std::string(20000, ']') + "}";
  const auto errors = parse_scene(text).errors;
  EXPECT_TRUE(has_error(errors, "/name", "expected a string, got an array"));
}

// --- particles ------------------------------------------------------------------------

TEST(Particles, GeneratedDefaults) {
  const Scene scene = scene_of(walls_scene());
  EXPECT_EQ(scene.particles.count, 64);
  EXPECT_EQ(scene.particles.density, 1.0);
  EXPECT_EQ(scene.particles.initial_solid_fraction, 0.3);
  EXPECT_EQ(scene.particles.radius.distribution, RadiusDistribution::uniform_mass);
  EXPECT_EQ(scene.particles.radius.min, 0.25);
  EXPECT_EQ(scene.particles.radius.max, 1.0);
  EXPECT_FALSE(scene.particles.listed());
  EXPECT_FALSE(scene.particles.from_packing());
}

TEST(Particles, CountMustBeAPositiveIntegerWithinTheLimit) {
  auto doc = walls_scene();
  doc["particles"]["count"] = 0;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/count", "must be an integer >= 1, got 0"));
  doc["particles"]["count"] = 2.5;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/count", "expected an integer, got a number"));
  doc["particles"]["count"] = 1e30;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/count", "must be an integer >= 1, got 1e+30"));
  doc["particles"]["count"] = 18446744073709551615ull;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/count", "must be an integer >= 1"));
  doc["particles"]["count"] = "many";
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/count", "expected an integer, got a string"));
  doc["particles"]["count"] = 1e3;  // an integral float is an integer
  EXPECT_EQ(scene_of(doc).particles.count, 1000);
  doc["particles"]["count"] = 101;
  SceneLimits limits;
  limits.max_particles = 100;
  EXPECT_TRUE(has_error(errors_of(doc, limits), "/particles/count",
                        "exceeds the limit max_particles = 100"));
}

TEST(Particles, RadiusRules) {
  auto doc = walls_scene();
  doc["particles"]["radius"]["max"] = 0.2;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/radius/max", "must be >= min (0.25)"));
  doc["particles"]["radius"] = {{"distribution", "uniform_radius"}, {"min", 0}, {"max", 1}};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/radius/min", "must be > 0"));
  doc["particles"]["radius"] = {{"distribution", "uniform_radius"}, {"min", 0.5}};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/radius/max", "required"));
  doc["particles"]["radius"] = {{"distribution", "uniform_mas"}, {"min", 0.5}, {"max", 1}};
  EXPECT_TRUE(
      has_error(errors_of(doc), "/particles/radius/distribution", "did you mean 'uniform_mass'?"));
  doc["particles"].erase("radius");
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/radius", "required"));
}

TEST(Particles, MonodisperseTakesMinOnlyOrMinEqualMax) {
  auto doc = walls_scene();
  doc["particles"]["radius"] = {{"distribution", "monodisperse"}, {"min", 0.5}};
  const Scene scene = scene_of(doc);
  EXPECT_EQ(scene.particles.radius.distribution, RadiusDistribution::monodisperse);
  EXPECT_EQ(scene.particles.radius.min, 0.5);
  EXPECT_EQ(scene.particles.radius.max, 0.5);
  doc["particles"]["radius"]["max"] = 0.5;
  EXPECT_TRUE(errors_of(doc).empty());
  doc["particles"]["radius"]["max"] = 0.6;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/radius/max", "must equal min (0.5)"));
}

TEST(Particles, DensityAndInitialSolidFraction) {
  auto doc = walls_scene();
  doc["particles"]["density"] = 0;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/density", "must be > 0"));
  doc["particles"]["density"] = 2.5;
  doc["particles"]["initial_solid_fraction"] = 0.9;
  EXPECT_EQ(scene_of(doc).particles.initial_solid_fraction, 0.9);
  EXPECT_EQ(scene_of(doc).particles.density, 2.5);
  doc["particles"]["initial_solid_fraction"] = 0.95;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/initial_solid_fraction",
                        "must be in (0, 0.9], got 0.95"));
}

TEST(Particles, ExactlyOneForm) {
  auto doc = walls_scene();
  doc["particles"] = json::object();
  EXPECT_TRUE(has_error(errors_of(doc), "/particles", "needs one form"));
  doc["particles"] = listed_scene()["particles"];
  doc["particles"]["count"] = 10;
  EXPECT_TRUE(has_error(errors_of(doc), "/particles",
                        "give exactly one form, found generated (count, radius, "
                        "initial_solid_fraction) and listed (discs)"));
}

TEST(Particles, ListedDiscs) {
  const Scene scene = scene_of(listed_scene());
  ASSERT_EQ(scene.particles.discs.size(), 2u);
  EXPECT_EQ(scene.particles.density, 2.0);
  EXPECT_EQ(scene.particles.discs[0].angular_velocity, 0.0);
  EXPECT_EQ(scene.particles.discs[1].angular_velocity, 0.5);
  EXPECT_EQ(scene.particles.discs[1].velocity, (Vec2{-1, 0}));

  auto doc = listed_scene();
  doc["particles"]["discs"][0].erase("velocity");
  EXPECT_EQ(scene_of(doc).particles.discs[0].velocity, (Vec2{0, 0}));
  doc["particles"]["discs"][1]["radius"] = -1;
  doc["particles"]["discs"][0].erase("position");
  auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/particles/discs/1/radius", "must be > 0, got -1"));
  EXPECT_TRUE(has_error(errors, "/particles/discs/0/position", "required"));

  doc = listed_scene();
  doc["particles"]["discs"][0]["position"] = {1.0};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/discs/0/position",
                        "expected an array of 2 numbers, got 1 elements"));
  doc["particles"]["discs"][0]["position"] = {1.0, "y"};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/discs/0/position/1", "expected a number"));
  doc["particles"]["discs"] = json::array();
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/discs", "at least one disc"));
  doc["particles"]["discs"] = listed_scene()["particles"]["discs"];
  SceneLimits limits;
  limits.max_particles = 1;
  EXPECT_TRUE(has_error(errors_of(doc, limits), "/particles/discs", "max_particles = 1"));
}

TEST(Particles, PackingForms) {
  const Scene scene = scene_of(packing_scene());
  EXPECT_EQ(scene.particles.from_file, "prep.ckpt");
  EXPECT_EQ(scene.particles.frame, 3);
  EXPECT_TRUE(scene.particles.from_packing());

  auto doc = packing_scene();
  // A job id stays beside the engine's scene, which only knows its discs come from a
  // packing given from outside; the writer puts it back.
  doc["particles"] = {{"from_job", "job-17"}, {"frame", 2}};
  const ParsedScene from_job = parse_scene(doc);
  ASSERT_TRUE(from_job.scene) << describe(from_job.errors);
  EXPECT_EQ(from_job.from_job, "job-17");
  EXPECT_TRUE(from_job.scene->particles.external_packing);
  EXPECT_TRUE(from_job.scene->particles.from_packing());
  EXPECT_FALSE(from_job.scene->particles.from_file);
  EXPECT_EQ(from_job.scene->particles.frame, 2);
  EXPECT_EQ(to_json(*from_job.scene, from_job.from_job)["particles"],
            json({{"from_job", "job-17"}, {"frame", 2}}));
  EXPECT_FALSE(parse_scene(packing_scene()).from_job);
  doc["particles"] = {{"from_job", "job-17"}, {"from_file", "a.h5"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/from_job", "not both"));
  doc["particles"] = {{"frame", 2}};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles", "needs from_file or from_job"));
  doc["particles"] = {{"from_file", "a.h5"}, {"frame", -1}};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/frame", "must be an integer >= 0"));
  doc["particles"] = {{"from_file", ""}};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/from_file", "must not be empty"));
  doc["particles"] = {{"from_file", "a.h5"}, {"density", 1.0}};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/density", "not allowed with a packing"));
}

// --- contact --------------------------------------------------------------------------

TEST(Contact, NormalIsRequiredWithDefaults) {
  auto doc = walls_scene();
  doc["contact"].erase("normal");
  EXPECT_TRUE(has_error(errors_of(doc), "/contact/normal", "required"));
  doc["contact"]["normal"] = {{"stiffness", 100}};
  const Scene scene = scene_of(doc);
  EXPECT_EQ(scene.contact.normal.model, NormalModel::hertz);
  EXPECT_EQ(scene.contact.normal.damping, 0.0);
  EXPECT_EQ(scene.contact.normal.stiffness, 100.0);
}

TEST(Contact, NormalRules) {
  auto doc = walls_scene();
  doc["contact"]["normal"]["stiffness"] = 0;
  doc["contact"]["normal"]["damping"] = -1;
  doc["contact"]["normal"]["model"] = "linaer";
  const auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/contact/normal/stiffness", "must be > 0, got 0"));
  EXPECT_TRUE(has_error(errors, "/contact/normal/damping", "must be >= 0, got -1"));
  EXPECT_TRUE(has_error(errors, "/contact/normal/model",
                        "must be one of 'hertz', 'linear', got 'linaer'; did you mean 'linear'?"));
}

TEST(Contact, AbsentBlocksAreNotComputed) {
  const Scene scene = scene_of(listed_scene());
  EXPECT_FALSE(scene.contact.tangential.has_value());
  EXPECT_FALSE(scene.contact.rolling.has_value());
  EXPECT_FALSE(scene.contact.rotation_threshold.has_value());
  const Scene full = scene_of(walls_scene());
  ASSERT_TRUE(full.contact.rotation_threshold.has_value());
  EXPECT_EQ(full.contact.rotation_threshold->mu_c, 0.5);
}

TEST(Contact, ThresholdReadingsDefaultToThePapersText) {
  const Scene scene = scene_of(walls_scene());
  ASSERT_TRUE(scene.contact.rotation_threshold.has_value());
  EXPECT_TRUE(scene.contact.rotation_threshold->default_reading());
  auto doc = walls_scene();
  doc["contact"]["rotation_threshold"] = {{"mu_c", 0.3},
                                          {"force_sum", "magnitude_of_sum"},
                                          {"torque", "sliding_only"},
                                          {"lever", "R_ij"},
                                          {"reset", "omega_only"}};
  const RotationThreshold t = *scene_of(doc).contact.rotation_threshold;
  EXPECT_EQ(t.force_sum, ThresholdForceSum::magnitude_of_sum);
  EXPECT_EQ(t.torque, ThresholdTorque::sliding_only);
  EXPECT_EQ(t.lever, ThresholdLever::R_ij);
  EXPECT_EQ(t.reset, ThresholdReset::omega_only);
}

TEST(Contact, ThresholdReadingErrorsNameTheMemberAndTheChoices) {
  auto doc = walls_scene();
  doc["contact"]["rotation_threshold"]["force_sum"] = "magnitude_of_sums";
  doc["contact"]["rotation_threshold"]["reset"] = 1;
  doc["contact"]["rotation_threshold"]["levr"] = "R_ij";
  const auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/contact/rotation_threshold/force_sum",
                        "must be one of 'sum_of_magnitudes', 'magnitude_of_sum', got "
                        "'magnitude_of_sums'; did you mean 'magnitude_of_sum'?"))
      << describe(errors);
  EXPECT_TRUE(has_error(errors, "/contact/rotation_threshold/reset", "expected a string"))
      << describe(errors);
  EXPECT_TRUE(has_error(errors, "/contact/rotation_threshold/levr", "did you mean 'lever'?"))
      << describe(errors);
}

TEST(Contact, MuDynamicDefaultsToFourFifthsOfMuStatic) {
  auto doc = walls_scene();
  doc["contact"]["tangential"].erase("mu_dynamic");
  doc["contact"]["tangential"].erase("damping");
  const Scene scene = scene_of(doc);
  ASSERT_TRUE(scene.contact.tangential.has_value());
  EXPECT_DOUBLE_EQ(scene.contact.tangential->mu_dynamic.value(), 0.32);
  EXPECT_EQ(scene.contact.tangential->damping, 0.0);
}

TEST(Contact, MuDynamicAboveMuStaticIsRejectedAtMuDynamic) {
  auto doc = walls_scene();
  doc["contact"]["rolling"]["mu_dynamic"] = 0.2;
  EXPECT_TRUE(has_error(errors_of(doc), "/contact/rolling/mu_dynamic",
                        "must be <= mu_static (0.1), got 0.2"));
}

TEST(Contact, SpringAndThresholdRules) {
  auto doc = walls_scene();
  doc["contact"]["tangential"].erase("mu_static");
  doc["contact"]["rolling"]["stiffness"] = -3;
  doc["contact"]["rotation_threshold"]["mu_c"] = -0.1;
  doc["contact"]["tangential"]["mu_dynamic"] = -1;
  const auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/contact/tangential/mu_static", "required"));
  EXPECT_TRUE(has_error(errors, "/contact/tangential/mu_dynamic", "must be >= 0"));
  EXPECT_TRUE(has_error(errors, "/contact/rolling/stiffness", "must be > 0"));
  EXPECT_TRUE(has_error(errors, "/contact/rotation_threshold/mu_c", "must be >= 0"));
  doc = walls_scene();
  doc["contact"]["tangential"] = nullptr;
  EXPECT_TRUE(has_error(errors_of(doc), "/contact/tangential", "expected an object, got null"));
}

// --- boundary -------------------------------------------------------------------------

TEST(Boundary, WallDiscsChoosesTheRowAndExcludesAFixedRadius) {
  auto doc = walls_scene();
  doc["boundary"]["wall_discs"] = "polydisperse";
  EXPECT_EQ(scene_of(doc).boundary.wall_discs, WallDiscs::polydisperse);
  doc["boundary"]["wall_disc_radius"] = 0.5;
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/wall_disc_radius",
                        "not allowed with wall_discs 'polydisperse'"));
  doc["boundary"]["wall_discs"] = "rough";
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/wall_discs",
                        "must be one of 'uniform', 'polydisperse', got 'rough'"));
  auto periodic = listed_scene();
  periodic["boundary"]["wall_discs"] = "uniform";
  EXPECT_TRUE(has_error(errors_of(periodic), "/boundary/wall_discs", "without walls"));
}

TEST(Boundary, WallsNeedPressureAndTakeOnlyWallFields) {
  auto doc = walls_scene();
  doc["boundary"] = {{"type", "walls"}, {"box", {10, 10}}, {"solid_fraction", 0.8}};
  auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/boundary/confining_pressure", "required"));
  EXPECT_TRUE(has_error(errors, "/boundary/box", "not allowed with walls"));
  EXPECT_TRUE(has_error(errors, "/boundary/solid_fraction", "not allowed with walls"));

  doc["boundary"] = {{"type", "walls"},
                     {"confining_pressure", 2.0},
                     {"aspect_ratio", 2.0},
                     {"wall_disc_radius", 0.5},
                     {"wall_mass", 30.0}};
  const Scene scene = scene_of(doc);
  EXPECT_EQ(scene.boundary.type, BoundaryType::walls);
  EXPECT_EQ(scene.boundary.aspect_ratio, 2.0);
  EXPECT_EQ(scene.boundary.wall_disc_radius, 0.5);
  EXPECT_EQ(scene.boundary.wall_mass, 30.0);
  doc["boundary"]["aspect_ratio"] = 0;
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/aspect_ratio", "must be > 0"));
  doc["boundary"].erase("aspect_ratio");
  EXPECT_EQ(scene_of(doc).boundary.aspect_ratio, 1.0);
  doc["boundary"]["confining_pressure"] = 0;
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/confining_pressure", "must be > 0"));
}

TEST(Boundary, WallsWithListedDiscsAreAnError) {
  auto doc = listed_scene();
  doc["boundary"] = {{"type", "walls"}, {"confining_pressure", 1.0}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/type", "walls need generated discs"));
}

TEST(Boundary, LeesEdwardsNeedsExactlyOneControl) {
  auto doc = walls_scene();
  doc["boundary"] = {{"type", "lees_edwards"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary",
                        "needs one of confining_pressure, solid_fraction and box"));
  doc["boundary"] = {
      {"type", "lees_edwards"}, {"confining_pressure", 1.0}, {"solid_fraction", 0.8}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary", "give exactly one of"));
  doc["boundary"] = {{"type", "lees_edwards"}, {"solid_fraction", 1.0}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/solid_fraction", "must be in (0, 1), got 1"));
  doc["boundary"] = {{"type", "lees_edwards"}, {"confining_pressure", 1.0}, {"wall_mass", 3}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/wall_mass", "not allowed without walls"));
}

TEST(Boundary, BarostatOnlyWithConfiningPressure) {
  auto doc = walls_scene();
  doc["protocol"][1] = {{"stage", "shear"}, {"shear_rate", 0.01}, {"steps", 10}};
  doc["protocol"][0]["solid_fraction"] = 0.8;
  doc["boundary"] = {
      {"type", "lees_edwards"}, {"solid_fraction", 0.8}, {"barostat", {{"mass", 1}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/barostat", "only with confining_pressure"));
  doc["boundary"] = {{"type", "lees_edwards"},
                     {"confining_pressure", 1.0},
                     {"barostat", {{"mass", 0}, {"damping", -1}}}};
  auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/boundary/barostat/mass", "must be > 0"));
  EXPECT_TRUE(has_error(errors, "/boundary/barostat/damping", "must be >= 0"));
  doc["boundary"]["barostat"] = {{"mass", 5}};
  const Scene scene = scene_of(doc);
  EXPECT_EQ(scene.boundary.barostat.mass, 5.0);
  EXPECT_FALSE(scene.boundary.barostat.damping.has_value());
}

TEST(Boundary, BoxOnlyForListedDiscsOrPackings) {
  auto doc = walls_scene();
  doc["boundary"] = {{"type", "lees_edwards"}, {"box", {20, 20}}};
  doc["protocol"] = {{{"stage", "shear"}, {"shear_rate", 0.01}, {"steps", 10}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/box", "not allowed with generated discs"));
  doc = packing_scene();
  doc["boundary"] = {{"type", "lees_edwards"}, {"box", {20, 20}}};
  doc["protocol"] = {{{"stage", "shear"}, {"shear_rate", 0.01}, {"steps", 10}}};
  doc.erase("output");
  EXPECT_TRUE(errors_of(doc).empty()) << describe(errors_of(doc));
}

TEST(Boundary, ListedDiscsNeedABoxAndMustLieInIt) {
  auto doc = listed_scene();
  doc["boundary"] = {{"type", "periodic"}, {"solid_fraction", 0.5}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/box", "listed discs need the box"));
  doc["boundary"] = {{"type", "periodic"}, {"box", {5, 10}}};
  auto errors = errors_of(doc);
  EXPECT_TRUE(
      has_error(errors, "/particles/discs/1/position", "lies outside the box [0, 5) x [0, 10)"));
  EXPECT_EQ(errors.size(), 1u) << describe(errors);
  doc["boundary"] = {{"type", "periodic"}, {"box", {10, -1}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/box/1", "must be > 0"));
}

TEST(Boundary, PeriodicRules) {
  auto doc = walls_scene();
  doc["boundary"] = {{"type", "periodic"}, {"confining_pressure", 1.0}};
  doc["protocol"] = {{{"stage", "compress"}, {"until", {{"pressure_tolerance", 0.01}}}}};
  EXPECT_TRUE(errors_of(doc).empty()) << describe(errors_of(doc));
  doc["boundary"] = {{"type", "periodic"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary", "needs one of"));
  doc["boundary"] = {
      {"type", "periodic"}, {"confining_pressure", 1.0}, {"barostat", json::object()}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/barostat", "not allowed with a periodic"));
  doc["boundary"] = {{"type", "periodc"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/boundary/type", "did you mean 'periodic'?"));
}

// --- protocol -------------------------------------------------------------------------

TEST(Protocol, MustBeANonEmptyArray) {
  auto doc = walls_scene();
  doc["protocol"] = json::array();
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol", "needs at least one stage"));
  doc["protocol"] = {{"stage", "run"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol", "expected an array of stages"));
  doc["protocol"] = {{{"stage", "sheer"}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/stage", "did you mean 'shear'?"));
  doc["protocol"] = {{{"steps", 5}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/stage", "required"));
}

TEST(Protocol, CompressDefaultsAndTargets) {
  const Scene scene = scene_of(walls_scene());
  ASSERT_EQ(scene.protocol.size(), 2u);
  EXPECT_EQ(scene.protocol[0].kind, StageKind::compress);
  EXPECT_EQ(scene.protocol[0].max_steps, 2'000'000);
  EXPECT_EQ(scene.protocol[0].until.kinetic_energy_per_disc, 1e-9);
  EXPECT_FALSE(scene.protocol[0].contact.has_value());

  auto doc = listed_scene();
  doc["protocol"] = {{{"stage", "compress"}, {"until", {{"kinetic_energy_per_disc", 1e-9}}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0", "a compress stage needs a target"));
  doc["protocol"][0]["solid_fraction"] = 0.7;
  EXPECT_TRUE(errors_of(doc).empty()) << describe(errors_of(doc));

  doc = walls_scene();
  doc["protocol"][0].erase("until");
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0", "needs an end: until"));
  doc["protocol"][0]["until"] = json::object();
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/until", "needs at least one criterion"));
  doc["protocol"][0]["until"] = {{"kinetic_energy_per_disc", 0}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/until/kinetic_energy_per_disc", "> 0"));
  doc["protocol"][0]["until"] = {{"kinetic_energy_per_disc", 1e-9}};
  doc["protocol"][0]["max_steps"] = 0;
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/max_steps", "must be an integer >= 1"));
  doc["protocol"][0]["max_steps"] = 2e9;
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/max_steps",
                        "exceeds the limit max_steps = 1000000000"));
}

TEST(Protocol, PressureToleranceNeedsAConfiningPressure) {
  auto doc = walls_scene();
  doc["boundary"] = {{"type", "lees_edwards"}, {"solid_fraction", 0.8}};
  doc["protocol"] = {{{"stage", "compress"}, {"until", {{"pressure_tolerance", 0.01}}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/until/pressure_tolerance",
                        "needs boundary.confining_pressure"));
}

TEST(Protocol, ShearRules) {
  auto doc = walls_scene();
  doc["protocol"][1]["shear_rate"] = 0.1;
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/shear_rate",
                        "give inertial_number or shear_rate, not both"));
  doc["protocol"][1] = {{"stage", "shear"}, {"strain", 1.0}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1",
                        "a 'shear' stage needs inertial_number or shear_rate"));
  doc["protocol"][1] = {{"stage", "shear"}, {"shear_rate", 0.1}, {"strain", 1.0}, {"steps", 5}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/steps", "give strain or steps, not both"));
  doc["protocol"][1] = {{"stage", "shear"}, {"shear_rate", 0.1}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1", "needs strain or steps"));
  doc["protocol"][1] = {{"stage", "shear"}, {"shear_rate", 0.1}, {"steps", 5}, {"time", 3}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/time", "not allowed in a 'shear' stage"));
  doc["protocol"][1] = {{"stage", "shear"}, {"shear_rate", -0.1}, {"steps", 5}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/shear_rate", "must be > 0"));
}

TEST(Protocol, ShearUntilTheCriticalState) {
  auto doc = walls_scene();
  doc["protocol"][1]["until"] = {{"critical_state", true}};
  const Scene scene = scene_of(doc);
  EXPECT_TRUE(scene.protocol[1].until.critical_state);
  EXPECT_TRUE(scene.protocol[1].strain.has_value());  // the cap
  EXPECT_FALSE(scene.protocol[0].until.critical_state);

  doc["protocol"][1]["until"] = {{"critical_state", false}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/until/critical_state",
                        "must be true (end the stage at the critical state, strain is the cap)"));
  doc["protocol"][1]["until"] = {{"critical_state", "yes"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/until/critical_state", "got a string"));
  doc["protocol"][1]["until"] = json::object();
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/until", "needs critical_state: true"));
  doc["protocol"][1]["until"] = {{"critical_state", true}, {"kinetic_energy_per_disc", 1e-9}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/until/kinetic_energy_per_disc",
                        "not allowed in a shear stage"));
  doc["protocol"][1]["until"] = {{"critical_state", true}, {"critcal", 1}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/until/critcal", "unknown field"));
  doc["protocol"][1]["until"] = true;
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/until", "expected an object"));

  // The cap is a strain, not a step count.
  doc["protocol"][1] = {
      {"stage", "shear"}, {"shear_rate", 0.1}, {"steps", 5}, {"until", {{"critical_state", true}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/steps", "give strain, not steps"));

  // Only a shear stage ends on the critical state.
  doc = walls_scene();
  doc["protocol"][0]["until"]["critical_state"] = true;
  EXPECT_TRUE(
      has_error(errors_of(doc), "/protocol/0/until/critical_state", "not allowed outside a shear"));
}

TEST(Protocol, ShearUntilAPreciseCriticalState) {
  auto doc = walls_scene();
  doc["protocol"][1]["until"] = {{"critical_state", true}, {"mu_star_error", 0.02}};
  const Scene scene = scene_of(doc);
  EXPECT_EQ(scene.protocol[1].until.mu_star_error, 0.02);
  EXPECT_EQ(to_json(scene)["protocol"][1]["until"]["mu_star_error"], 0.02);

  doc["protocol"][1]["until"] = {{"critical_state", true}, {"mu_star_error", -1}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/until/mu_star_error", "must be > 0"));
  doc["protocol"][1]["until"] = {{"mu_star_error", 0.02}};
  auto errors = errors_of(doc);
  ASSERT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_TRUE(has_error(errors, "/protocol/1/until", "needs critical_state: true"));

  doc = walls_scene();
  doc["protocol"][0]["until"]["mu_star_error"] = 0.1;
  errors = errors_of(doc);
  ASSERT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_TRUE(
      has_error(errors, "/protocol/0/until/mu_star_error", "not allowed outside a shear stage"));
}

TEST(Protocol, InertialNumberNeedsAConfiningPressure) {
  auto doc = walls_scene();
  doc["boundary"] = {{"type", "lees_edwards"}, {"solid_fraction", 0.8}};
  doc["protocol"][0].erase("until");
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/inertial_number",
                        "needs boundary.confining_pressure"));
}

TEST(Protocol, ShearIsInvalidOnAPeriodicBoundary) {
  auto doc = listed_scene();
  doc["protocol"] = {{{"stage", "shear"}, {"shear_rate", 0.1}, {"steps", 10}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/stage", "not periodic"));
}

TEST(Protocol, StepsAboveTheLimit) {
  auto doc = listed_scene();
  doc["protocol"][0]["steps"] = 1001;
  SceneLimits limits;
  limits.max_steps = 1000;
  EXPECT_TRUE(
      has_error(errors_of(doc, limits), "/protocol/0/steps", "exceeds the limit max_steps = 1000"));
  doc["protocol"][0]["steps"] = 1000;
  EXPECT_TRUE(errors_of(doc, limits).empty());
}

TEST(Protocol, RelaxRules) {
  auto doc = listed_scene();
  doc["protocol"] = {{{"stage", "relax"}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0", "a relax stage needs until, steps"));
  doc["protocol"] = {{{"stage", "relax"}, {"steps", 10}, {"max_steps", 100}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/max_steps", "not allowed with steps"));
  doc["protocol"] = {{{"stage", "relax"}, {"until", {{"kinetic_energy_per_disc", 1e-6}}}}};
  Scene scene = scene_of(doc);
  EXPECT_EQ(scene.protocol[0].max_steps, 2'000'000);
  doc["protocol"] = {{{"stage", "relax"}, {"steps", 10}}};
  scene = scene_of(doc);
  EXPECT_EQ(scene.protocol[0].steps, 10);
  EXPECT_FALSE(scene.protocol[0].max_steps.has_value());
  doc["protocol"] = {{{"stage", "relax"}, {"steps", 10}, {"solid_fraction", 0.5}}};
  EXPECT_TRUE(
      has_error(errors_of(doc), "/protocol/0/solid_fraction", "not allowed in a 'relax' stage"));
}

TEST(Protocol, RunRules) {
  auto doc = listed_scene();
  doc["protocol"][0]["time"] = 1.0;
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/time", "give steps or time, not both"));
  doc["protocol"][0] = {{"stage", "run"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0", "needs steps or time"));
  doc["protocol"][0] = {{"stage", "run"}, {"time", 2.0}};
  EXPECT_EQ(scene_of(doc).protocol[0].time, 2.0);
  doc["protocol"][0] = {{"stage", "run"}, {"step", 2}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/step", "did you mean 'steps'?"));
  doc["protocol"][0] = {{"stage", "run"}, {"steps", 5}, {"until", json::object()}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/until", "not allowed in a 'run' stage"));
}

// --- stage contact overrides ----------------------------------------------------------

TEST(StageContact, NamedBlocksReplaceNullRemovesUnnamedStay) {
  auto doc = walls_scene();
  doc["protocol"][0]["contact"] = {{"normal", {{"model", "linear"}, {"stiffness", 5e3}}},
                                   {"tangential", nullptr},
                                   {"rotation_threshold", {{"mu_c", 0.1}}}};
  const Scene scene = scene_of(doc);
  ASSERT_TRUE(scene.protocol[0].contact.has_value());
  const ContactModel& stage = *scene.protocol[0].contact;
  EXPECT_EQ(stage.normal.model, NormalModel::linear);
  EXPECT_EQ(stage.normal.stiffness, 5e3);
  EXPECT_EQ(stage.normal.damping, 0.0);  // a replaced block takes its own defaults
  EXPECT_FALSE(stage.tangential.has_value());
  ASSERT_TRUE(stage.rolling.has_value());
  EXPECT_EQ(stage.rolling->stiffness, 2e3);
  ASSERT_TRUE(stage.rotation_threshold.has_value());
  EXPECT_EQ(stage.rotation_threshold->mu_c, 0.1);
  // The scene's own model is untouched, and a stage without contact has none.
  EXPECT_EQ(scene.contact.normal.model, NormalModel::hertz);
  EXPECT_TRUE(scene.contact.tangential.has_value());
  EXPECT_FALSE(scene.protocol[1].contact.has_value());
}

TEST(StageContact, EmptyOverrideIsTheScenesModel) {
  auto doc = walls_scene();
  doc["protocol"][1]["contact"] = json::object();
  const Scene scene = scene_of(doc);
  ASSERT_TRUE(scene.protocol[1].contact.has_value());
  EXPECT_EQ(scene.protocol[1].contact->tangential->mu_static, 0.4);
  EXPECT_EQ(scene.protocol[1].contact->rotation_threshold->mu_c, 0.5);
}

TEST(StageContact, NormalCannotBeRemoved) {
  auto doc = walls_scene();
  doc["protocol"][0]["contact"] = {{"normal", nullptr}};
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/0/contact/normal", "cannot be removed"));
}

TEST(StageContact, OverrideBlocksAreValidated) {
  auto doc = walls_scene();
  doc["protocol"][1]["contact"] = {
      {"rolling", {{"stiffness", 1}, {"mu_static", 0.1}, {"mu_dynamic", 0.3}}},
      {"tangental", nullptr}};
  auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/protocol/1/contact/rolling/mu_dynamic", "must be <= mu_static"));
  EXPECT_TRUE(has_error(errors, "/protocol/1/contact/tangental", "did you mean 'tangential'?"));
  doc["protocol"][1]["contact"] = "none";
  EXPECT_TRUE(has_error(errors_of(doc), "/protocol/1/contact", "expected an object, got a string"));
}

// --- integration ----------------------------------------------------------------------

TEST(Integration, DefaultsAndPresets) {
  Scene scene = scene_of(walls_scene());
  EXPECT_EQ(scene.integration.dt_fraction, 0.02);
  EXPECT_FALSE(scene.integration.dt.has_value());
  EXPECT_EQ(scene.integration.max_overlap, 1.0);
  EXPECT_EQ(scene.integration.skin, 0.0);
  EXPECT_EQ(scene.integration.preset, Preset::none);

  auto doc = walls_scene();
  doc["integration"] = {{"preset", "fast"}};
  EXPECT_EQ(scene_of(doc).integration.dt_fraction, 0.05);
  doc["integration"] = {{"preset", "accurate"}};
  EXPECT_EQ(scene_of(doc).integration.dt_fraction, 0.005);
  doc["integration"] = {{"preset", "balanced"}};
  EXPECT_EQ(scene_of(doc).integration.dt_fraction, 0.02);
  // An explicit value wins over the preset.
  doc["integration"] = {{"preset", "fast"}, {"dt", 1e-4}};
  scene = scene_of(doc);
  EXPECT_EQ(scene.integration.dt, 1e-4);
  EXPECT_FALSE(scene.integration.dt_fraction.has_value());
  EXPECT_EQ(scene.integration.preset, Preset::fast);
  doc["integration"] = {{"preset", "accurate"}, {"dt_fraction", 0.1}};
  EXPECT_EQ(scene_of(doc).integration.dt_fraction, 0.1);
  doc["integration"] = {{"preset", "slow"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/integration/preset", "must be one of 'fast'"));
}

TEST(Integration, Rules) {
  auto doc = walls_scene();
  doc["integration"] = {{"dt", 1e-4}, {"dt_fraction", 0.02}};
  EXPECT_TRUE(has_error(errors_of(doc), "/integration/dt_fraction", "give dt or dt_fraction"));
  doc["integration"] = {
      {"dt_fraction", 0.6}, {"max_overlap", 1.5}, {"skin", -1}, {"characteristic_overlap", 0}};
  auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/integration/dt_fraction", "must be in (0, 0.5], got 0.6"));
  EXPECT_TRUE(has_error(errors, "/integration/max_overlap", "must be in (0, 1], got 1.5"));
  EXPECT_TRUE(has_error(errors, "/integration/skin", "must be >= 0"));
  EXPECT_TRUE(has_error(errors, "/integration/characteristic_overlap", "must be > 0"));
  doc["integration"] = {{"dt", 0}};
  EXPECT_TRUE(has_error(errors_of(doc), "/integration/dt", "must be > 0"));
  doc["integration"] = {{"dt_fraction", 0.5}, {"max_overlap", 1}};
  EXPECT_TRUE(errors_of(doc).empty());
}

TEST(Integration, HertzContactTimeNeedsAForceScale) {
  auto doc = listed_scene();
  doc["contact"]["normal"]["model"] = "hertz";
  EXPECT_TRUE(errors_of(doc).empty()) << "moving discs give the scale";
  doc["particles"]["discs"][0]["velocity"] = {0, 0};
  doc["particles"]["discs"][1]["velocity"] = {0, 0};
  EXPECT_TRUE(has_error(errors_of(doc), "/integration", "needs a force scale"));
  doc["integration"] = {{"dt_fraction", 0.01}};
  EXPECT_TRUE(has_error(errors_of(doc), "/integration/dt_fraction", "needs a force scale"));
  doc["integration"] = {{"dt_fraction", 0.01}, {"characteristic_overlap", 1e-3}};
  EXPECT_TRUE(errors_of(doc).empty());
  doc["integration"] = {{"dt", 1e-4}};
  EXPECT_TRUE(errors_of(doc).empty());
  doc["contact"]["normal"]["model"] = "linear";
  doc.erase("integration");
  EXPECT_TRUE(errors_of(doc).empty()) << "a linear contact time needs no overlap";
}

// --- output ---------------------------------------------------------------------------

TEST(Output, Intervals) {
  auto doc = walls_scene();
  doc["output"] = {{"observables_every", {{"strain", 0.01}}},
                   {"frames_every", {{"steps", 100}}},
                   {"checkpoint_every", {{"seconds", 30}}}};
  const Scene scene = scene_of(doc);
  ASSERT_TRUE(scene.output.observables_every && scene.output.frames_every &&
              scene.output.checkpoint_every);
  EXPECT_EQ(scene.output.observables_every->unit, IntervalUnit::strain);
  EXPECT_EQ(scene.output.observables_every->value, 0.01);
  EXPECT_EQ(scene.output.frames_every->unit, IntervalUnit::steps);
  EXPECT_EQ(scene.output.frames_every->value, 100.0);
  EXPECT_EQ(scene.output.checkpoint_every->unit, IntervalUnit::seconds);

  doc["output"] = {{"frames_every", {{"steps", 100}, {"time", 1.0}}}};
  EXPECT_TRUE(
      has_error(errors_of(doc), "/output/frames_every", "give exactly one of strain, steps, time"));
  doc["output"] = {{"frames_every", json::object()}};
  EXPECT_TRUE(has_error(errors_of(doc), "/output/frames_every", "needs one of"));
  doc["output"] = {{"observables_every", {{"strain", 0}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/output/observables_every/strain", "must be > 0"));
  doc["output"] = {{"observables_every", {{"steps", 1.5}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/output/observables_every/steps", "expected an integer"));
  doc["output"] = {{"observables_every", {{"seconds", 1}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/output/observables_every/seconds", "unknown field"));
  doc["output"] = {{"checkpoint_every", {{"time", 1}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/output/checkpoint_every/time", "unknown field"));
}

TEST(Output, StrainIntervalNeedsAShearStage) {
  auto doc = listed_scene();
  doc["output"] = {{"observables_every", {{"strain", 0.01}}}};
  EXPECT_TRUE(has_error(errors_of(doc), "/output/observables_every/strain", "needs a shear stage"));
}

TEST(Output, Fields) {
  Scene scene = scene_of(walls_scene());
  EXPECT_TRUE(scene.output.fields.position && scene.output.fields.velocity &&
              scene.output.fields.angle && scene.output.fields.angular_velocity);
  EXPECT_FALSE(scene.output.fields.force || scene.output.fields.torque ||
               scene.output.fields.contacts);

  auto doc = walls_scene();
  doc["output"] = {{"fields", {"position", "contacts", "radius", "mass", "id", "kind"}}};
  scene = scene_of(doc);
  EXPECT_TRUE(scene.output.fields.position);
  EXPECT_TRUE(scene.output.fields.contacts);
  EXPECT_FALSE(scene.output.fields.velocity);
  EXPECT_FALSE(scene.output.fields.angle);
  doc["output"] = {{"fields", {"postion", 3}}};
  auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/output/fields/0", "did you mean 'position'?"));
  EXPECT_TRUE(has_error(errors, "/output/fields/1", "expected a string"));
  doc["output"] = {{"fields", "position"}};
  EXPECT_TRUE(has_error(errors_of(doc), "/output/fields", "expected an array"));
}

}  // namespace
}  // namespace shearcell::json::testing

// to_json(Scene) writes every default explicitly, and reads back to the same scene.
#include <gtest/gtest.h>

#include <filesystem>

#include "scene_equality.h"
#include "scene_fixtures.h"

namespace shearcell::json::testing {
namespace {

using nlohmann::json;

std::vector<std::pair<std::string, json>> every_scene() {
  std::vector<std::pair<std::string, json>> scenes{
      {"walls", walls_scene()}, {"listed", listed_scene()}, {"packing", packing_scene()}};
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(SHEARCELL_API_DIR) + "/examples")) {
    if (entry.path().extension() != ".json") continue;
    scenes.emplace_back(entry.path().filename().string(),
                        json::parse(read_api_file("examples/" + entry.path().filename().string())));
  }
  return scenes;
}

TEST(SceneRoundTrip, WrittenSceneParsesToTheSameScene) {
  for (const auto& [label, doc] : every_scene()) {
    SCOPED_TRACE(label);
    const Scene first = scene_of(doc);
    const json written = to_json(first);
    const Scene second = scene_of(written);
    EXPECT_EQ(first_difference(first, second), "");
    EXPECT_EQ(to_json(second), written);
    // And through text, as a trajectory stores it.
    const auto reparsed = parse_scene(written.dump());
    ASSERT_TRUE(reparsed.scene.has_value()) << describe(reparsed.errors);
    EXPECT_EQ(first_difference(first, *reparsed.scene), "");
  }
}

TEST(SceneRoundTrip, TheComparisonSeesAChangedField) {
  const Scene scene = scene_of(packing_scene());
  Scene changed = scene;
  changed.integration.skin += 0.1;
  EXPECT_EQ(first_difference(scene, changed), "integration");
  changed = scene;
  changed.protocol[2].contact->rolling->mu_dynamic = 0.01;
  EXPECT_EQ(first_difference(scene, changed), "protocol[2].contact.rolling");
}

TEST(SceneRoundTrip, LiteralTextParses) {
  const auto parsed = parse_scene("{}");
  EXPECT_FALSE(parsed.errors.empty());
}

TEST(SceneRoundTrip, DefaultsAreWrittenExplicitly) {
  auto doc = walls_scene();
  doc["contact"]["tangential"].erase("mu_dynamic");
  doc["contact"]["normal"].erase("model");
  const json written = to_json(scene_of(doc));
  EXPECT_EQ(written["seed"], 1);
  EXPECT_EQ(written["particles"]["density"], 1.0);
  EXPECT_EQ(written["particles"]["initial_solid_fraction"], 0.3);
  EXPECT_EQ(written["contact"]["normal"]["model"], "hertz");
  EXPECT_DOUBLE_EQ(written["contact"]["tangential"]["mu_dynamic"].get<double>(), 0.32);
  EXPECT_EQ(written["boundary"]["aspect_ratio"], 1.0);
  EXPECT_EQ(written["protocol"][0]["max_steps"], 2'000'000);
  EXPECT_EQ(written["integration"]["dt_fraction"], 0.02);
  EXPECT_EQ(written["integration"]["max_overlap"], 1.0);
  EXPECT_EQ(written["integration"]["skin"], 0.0);
  EXPECT_EQ(written["output"]["fields"],
            json({"position", "velocity", "angle", "angular_velocity"}));
  EXPECT_FALSE(written["contact"].contains("bogus"));
}

TEST(SceneRoundTrip, StageContactIsWrittenAsAFullOverride) {
  const json written = to_json(scene_of(packing_scene()));
  const json& compress = written["protocol"][0]["contact"];
  EXPECT_EQ(compress["normal"]["model"], "linear");
  EXPECT_TRUE(compress["tangential"].is_null());
  EXPECT_TRUE(compress["rolling"].is_null());
  EXPECT_TRUE(compress["rotation_threshold"].is_null());
  const json& shear = written["protocol"][2]["contact"];
  EXPECT_EQ(shear["normal"]["model"], "hertz");  // merged from the scene
  EXPECT_EQ(shear["rolling"]["mu_dynamic"], 0.0);
  EXPECT_FALSE(written["protocol"][3].contains("contact"));
}

TEST(SceneRoundTrip, PresetIsKeptBesideItsFraction) {
  const json written = to_json(scene_of(packing_scene()));
  EXPECT_EQ(written["integration"]["preset"], "accurate");
  EXPECT_EQ(written["integration"]["dt_fraction"], 0.005);
  EXPECT_EQ(written["output"]["checkpoint_every"], json({{"seconds", 60.0}}));
  EXPECT_EQ(written["output"]["frames_every"], json({{"time", 1.5}}));
  EXPECT_EQ(written["output"]["fields"], json({"position", "force", "torque", "contacts"}));
}

}  // namespace
}  // namespace shearcell::json::testing

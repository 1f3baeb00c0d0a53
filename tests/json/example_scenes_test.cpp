// The example scenes users run must stay valid, and say what their names promise.
#include <gtest/gtest.h>

#include <filesystem>

#include "scene_fixtures.h"

namespace shearcell::json::testing {
namespace {

Scene example(const std::string& file) {
  const auto parsed = parse_scene(read_api_file("examples/" + file));
  EXPECT_TRUE(parsed.errors.empty()) << file << ":\n" << describe(parsed.errors);
  return parsed.scene.value_or(Scene{});
}

TEST(ExampleScenes, EveryExampleParses) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(SHEARCELL_API_DIR) + "/examples")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    const auto parsed = parse_scene(read_api_file("examples/" + entry.path().filename().string()));
    EXPECT_TRUE(parsed.errors.empty()) << describe(parsed.errors);
    ++count;
  }
  EXPECT_GE(count, 4);
}

TEST(ExampleScenes, PaperWallsIsThePapersSetup) {
  const Scene scene = example("paper_walls.json");
  EXPECT_EQ(scene.particles.count, 1024);
  EXPECT_EQ(scene.boundary.type, BoundaryType::walls);
  EXPECT_EQ(scene.boundary.confining_pressure, 1.0);
  EXPECT_EQ(scene.contact.tangential->mu_dynamic, 0.32);
  EXPECT_EQ(scene.contact.rolling->mu_static, 0.1);
  EXPECT_EQ(scene.contact.rotation_threshold->mu_c, 0.5);
  ASSERT_EQ(scene.protocol.size(), 2u);
  EXPECT_EQ(scene.protocol[1].inertial_number, 1e-3);
  // A fixed strain of 1, analysed afterwards: at 1024 discs `until: critical_state`
  // stopped on windows of 0.014-0.32 strain with error bars 1.5-3x the long run's.
  EXPECT_EQ(scene.protocol[1].strain, 1.0);
  EXPECT_FALSE(scene.protocol[1].until.critical_state);
  EXPECT_TRUE(scene.output.fields.contacts);
}

TEST(ExampleScenes, QuickShearCompressesWithoutFriction) {
  const Scene scene = example("quick_shear.json");
  EXPECT_EQ(scene.particles.count, 256);
  EXPECT_EQ(scene.boundary.type, BoundaryType::lees_edwards);
  ASSERT_TRUE(scene.protocol[0].contact.has_value());
  EXPECT_FALSE(scene.protocol[0].contact->tangential.has_value());
  EXPECT_FALSE(scene.protocol[0].contact->rolling.has_value());
  EXPECT_TRUE(scene.contact.tangential.has_value());
  EXPECT_EQ(scene.protocol[1].strain, 1.5);  // the cap: the shear ends at the critical state
  EXPECT_TRUE(scene.protocol[1].until.critical_state);
  EXPECT_EQ(scene.output.frames_every->value, 0.05);
  EXPECT_EQ(scene.output.observables_every->value, 0.005);
}

TEST(ExampleScenes, BenchmarkUsesTheLammpsEquivalentParameters) {
  const Scene scene = example("lees_edwards_benchmark.json");
  EXPECT_EQ(scene.particles.count, 1024);
  EXPECT_EQ(scene.boundary.solid_fraction, 0.84);
  EXPECT_EQ(scene.contact.tangential->stiffness, 4e4);
  EXPECT_EQ(scene.contact.tangential->mu_dynamic, 0.4);
  EXPECT_EQ(scene.contact.rolling->stiffness, 1e4);
  EXPECT_EQ(scene.contact.rolling->damping, 50.0);
  EXPECT_EQ(scene.integration.dt, 5e-4);
  EXPECT_EQ(scene.protocol[1].shear_rate, 0.01);
}

TEST(ExampleScenes, BinaryImpactIsHeadOn) {
  const Scene scene = example("binary_impact.json");
  ASSERT_EQ(scene.particles.discs.size(), 2u);
  EXPECT_EQ(scene.particles.discs[0].velocity[0], -scene.particles.discs[1].velocity[0]);
  EXPECT_EQ(scene.particles.discs[0].position[1], scene.particles.discs[1].position[1]);
  EXPECT_EQ(scene.boundary.type, BoundaryType::periodic);
}

}  // namespace
}  // namespace shearcell::json::testing

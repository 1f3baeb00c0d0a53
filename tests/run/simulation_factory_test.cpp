// make_simulation builds the same Simulation from each packing source the CLI and the
// service name: the scene's own discs, a trajectory frame (fresh springs), a checkpoint
// (springs kept; a trajectory's checkpoint beside it), and a resume.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io_fixtures.h"
#include "shearcell/io/checkpoint_file.h"
#include "shearcell/run/run_recorder.h"
#include "shearcell/run/simulation_factory.h"

namespace shearcell::run {
namespace {

using io::testing::TempDir;

/// Two overlapping discs sliding past each other: a contact with a tangential spring.
Scene sliding_pair() {
  Scene s;
  s.name = "pair";
  s.particles.discs = {ListedDisc{{4.0, 5.0}, 0.5, {0, 0.1}, 0},
                       ListedDisc{{4.95, 5.0}, 0.5, {0, -0.1}, 0}};
  s.boundary.type = BoundaryType::periodic;
  s.boundary.box = Vec2{10, 10};
  s.contact.normal = {NormalModel::linear, 1e4, 1};
  s.contact.tangential = SpringLaw{8e3, 1, 0.4, 0.32};
  Stage run;
  run.kind = StageKind::run;
  run.steps = 40;
  s.protocol = {run};
  s.integration.dt = 1e-4;
  s.output.frames_every = Interval{IntervalUnit::steps, 10};
  s.output.observables_every = Interval{IntervalUnit::steps, 10};
  return s;
}

/// Runs the pair, recording its trajectory; returns its final state.
Snapshot record_pair(const std::string& trajectory) {
  const Scene scene = sliding_pair();
  auto sim = make_simulation(scene, PackingSource::of(scene), {});
  RecorderOptions options;
  options.trajectory_path = trajectory;
  options.scene_json = "{}";
  RunRecorder recorder(scene, options, nullptr, nullptr);
  CancelToken cancel;
  EXPECT_EQ(sim->run(recorder, cancel).status, RunStatus::succeeded);
  recorder.finish();
  return sim->snapshot();
}

Scene from_file(const std::string& path, std::optional<std::int64_t> frame) {
  Scene s = sliding_pair();
  s.particles.discs.clear();
  s.particles.from_file = path;
  s.particles.frame = frame;
  return s;
}

TEST(MakeSimulation, SceneDiscsAreTheGeneratedPacking) {
  Scene generated;
  generated.seed = 3;
  generated.particles.count = 16;
  generated.boundary.type = BoundaryType::periodic;
  generated.boundary.solid_fraction = 0.5;
  generated.contact.normal = {NormalModel::linear, 1e4, 1};
  Stage compress;
  compress.kind = StageKind::compress;
  compress.until.kinetic_energy_per_disc = 1e-6;
  generated.protocol = {compress};
  generated.integration.dt = 1e-4;
  const PackingSource source = PackingSource::of(generated);
  EXPECT_EQ(source.kind, PackingSource::Kind::scene);
  const auto sim = make_simulation(generated, source, {});
  ASSERT_FALSE(sim->setup_failure()) << sim->setup_failure()->message;
  const Snapshot s = sim->snapshot();
  EXPECT_EQ(s.discs.size(), 16u);
  EXPECT_EQ(s.discs.x, Simulation(generated).snapshot().discs.x) << "the seed's packing";
}

TEST(MakeSimulation, FromATrajectoryFrameTakesItsDiscsWithFreshSprings) {
  TempDir dir;
  const std::string trajectory = dir.file("pair.h5");
  const Snapshot final_state = record_pair(trajectory);
  ASSERT_FALSE(final_state.springs.empty()) << "the pair must be in contact";

  const Scene scene = from_file(trajectory, 2);
  const PackingSource source = PackingSource::of(scene);
  ASSERT_EQ(source.kind, PackingSource::Kind::trajectory_frame);
  const auto sim = make_simulation(scene, source, {});
  ASSERT_FALSE(sim->setup_failure());
  const Snapshot frame = io::read_trajectory_frame(trajectory, 2);
  const Snapshot s = sim->snapshot();
  EXPECT_EQ(s.discs.x, frame.discs.x);
  EXPECT_EQ(s.discs.vy, frame.discs.vy);
  EXPECT_NE(s.discs.x, final_state.discs.x) << "frame 2 is step 20, not the end";
  // Fresh springs: the setup's force pass has stretched them by one step only.
  ASSERT_FALSE(s.springs.empty());
  EXPECT_LT(std::abs(s.springs[0].xi_t), 0.1 * std::abs(final_state.springs[0].xi_t));
}

TEST(MakeSimulation, FromATrajectoryWithoutFrameTakesTheCheckpointBesideIt) {
  TempDir dir;
  const std::string trajectory = dir.file("pair.h5");
  const Snapshot final_state = record_pair(trajectory);
  const Scene scene = from_file(trajectory, std::nullopt);
  ASSERT_EQ(PackingSource::of(scene).kind, PackingSource::Kind::checkpoint);
  // No checkpoint beside it: the typed error says the file is a trajectory.
  EXPECT_THROW(make_simulation(scene, PackingSource::of(scene), {}), io::TrajectoryNotCheckpoint);

  io::write_checkpoint(trajectory + ".ckpt", final_state, "{}");
  const auto sim = make_simulation(scene, PackingSource::of(scene), {});
  const Snapshot s = sim->snapshot();
  EXPECT_EQ(s.discs.x, final_state.discs.x);
  ASSERT_EQ(s.springs.size(), final_state.springs.size());
  // Kept (the setup's force pass adds one step's stretch), not started afresh.
  EXPECT_NEAR(s.springs[0].xi_t, final_state.springs[0].xi_t,
              0.1 * std::abs(final_state.springs[0].xi_t));
}

TEST(MakeSimulation, AMissingPackingIsAnIoErrorNotTheTrajectoryCase) {
  TempDir dir;
  const Scene scene = from_file(dir.file("missing.h5"), std::nullopt);
  try {
    make_simulation(scene, PackingSource::of(scene), {});
    FAIL() << "no error";
  } catch (const io::TrajectoryNotCheckpoint&) {
    FAIL() << "a missing file is not a trajectory";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.h5"), std::string::npos) << e.what();
  }
}

TEST(MakeSimulation, ResumeContinuesTheCheckpointsCursor) {
  TempDir dir;
  const Snapshot final_state = record_pair(dir.file("pair.h5"));
  Scene scene = sliding_pair();
  scene.protocol[0].steps = 60;
  const auto sim = make_simulation(scene, PackingSource::resuming(final_state), {});
  EXPECT_EQ(sim->cursor().step, 40);
  EXPECT_EQ(sim->snapshot().discs.x, final_state.discs.x);
}

}  // namespace
}  // namespace shearcell::run

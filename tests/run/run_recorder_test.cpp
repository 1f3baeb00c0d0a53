// The recorder writes what it is given, checkpoints on demand, and forwards everything.
#include <gtest/gtest.h>

#include "io_fixtures.h"
#include "shearcell/io/checkpoint_file.h"
#include "shearcell/run/run_recorder.h"

namespace shearcell::io {
namespace {

using namespace shearcell::io::testing;
using run::RecorderOptions;
using run::RunRecorder;

struct Counting : RunObserver {
  void on_start(const RunInfo&) override { ++start; }
  void on_progress(const Progress&) override { ++progress; }
  void on_observables(const ObservableRecord&) override { ++records; }
  void on_frame(const Frame&) override { ++frames; }
  void on_checkpoint(const Snapshot&) override { ++checkpoints; }
  void on_contact_forces(const ObservableRecord&, const std::vector<ContactForce>&) override {
    ++forces;
  }
  int start = 0, progress = 0, records = 0, frames = 0, checkpoints = 0, forces = 0;
};

TEST(RunRecorder, WritesForwardsAndCheckpoints) {
  TempDir dir;
  Scene scene;
  scene.seed = 9;
  scene.boundary.type = BoundaryType::walls;
  scene.protocol = {Stage{}};
  RecorderOptions o;
  o.trajectory_path = dir.file("r.h5");
  o.checkpoint_path = dir.file("r.h5.ckpt");
  o.scene_json = R"({"name": "recorder"})";
  Counting down;
  analysis::RunAnalysis analysis;
  {
    RunRecorder rec(scene, o, &down, &analysis);
    RunInfo info = make_header(6, BoundaryType::walls, {}).info;
    rec.on_start(info);
    rec.on_progress(Progress{});
    const DiscState d = make_discs(6, 1);
    const CellState c = make_cell(1);
    for (int k = 0; k < 3; ++k) {
      rec.on_observables(make_record(k));
      rec.on_contact_forces(make_record(k), {});
      rec.on_frame(Frame{k, 100 * k, 0.1 * k, d, c, nullptr});
    }
    Snapshot s;
    s.discs = d;
    s.cursor.frames_written = 3;
    s.cursor.observables_written = 3;
    rec.on_checkpoint(s);
    // The checkpoint never counts more than the file holds: the trajectory was flushed.
    EXPECT_EQ(read_trajectory_observables(o.trajectory_path).size(), 3u);
    rec.finish();
    rec.finish();  // idempotent
  }
  EXPECT_EQ(down.start, 1);
  EXPECT_EQ(down.progress, 1);
  EXPECT_EQ(down.records, 3);
  EXPECT_EQ(down.forces, 3);
  EXPECT_EQ(down.frames, 3);
  EXPECT_EQ(down.checkpoints, 1);
  std::string scene_json;
  const Snapshot back = read_checkpoint(o.checkpoint_path, &scene_json);
  EXPECT_EQ(scene_json, o.scene_json);
  EXPECT_EQ(back.cursor.frames_written, 3);
  EXPECT_EQ(read_trajectory_frame(o.trajectory_path, -1).discs.size(), 6u);
}

TEST(RunRecorder, RadiusMassIdKindWithoutFrames) {
  TempDir dir;
  Scene scene;
  scene.protocol = {Stage{}};
  RecorderOptions o;
  o.trajectory_path = dir.file("noframes.h5");
  {
    RunRecorder rec(scene, o, nullptr, nullptr);
    rec.on_start(make_header(4, BoundaryType::periodic, {}).info);
    Snapshot s;
    s.discs = make_discs(4, 2);
    rec.on_checkpoint(s);
    rec.finish();
    const hid_t f = H5Fopen(o.trajectory_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_TRUE(same_bits(read_dataset<double>(f, "/particles/discs/radius", H5T_NATIVE_DOUBLE),
                          s.discs.radius));
    EXPECT_EQ(read_dataset<std::int64_t>(f, "/particles/discs/id", H5T_NATIVE_INT64), s.discs.id);
    H5Fclose(f);
  }
}

}  // namespace
}  // namespace shearcell::io

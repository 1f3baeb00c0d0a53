// Checkpoints: every Snapshot field back bit for bit, and the atomic replacement.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io_fixtures.h"
#include "shearcell/io/checkpoint_file.h"

namespace shearcell::io {
namespace {

using namespace shearcell::io::testing;

Snapshot make_snapshot(std::size_t n, int salt) {
  Snapshot s;
  s.discs = make_discs(n, salt);
  if (n > 0) s.discs.x[0] = std::numeric_limits<double>::quiet_NaN();  // payload survives too
  for (std::size_t k = 0; k < 2 * n; ++k) {
    s.springs.push_back(ContactSpring{static_cast<std::int32_t>(k % n),
                                      static_cast<std::int32_t>((k + 1) % n), awkward(k, salt),
                                      awkward(k, salt + 3), static_cast<std::uint8_t>(k % 2),
                                      static_cast<std::uint8_t>((k / 2) % 2)});
  }
  s.cell = make_cell(salt);
  s.cursor.step = 123456789012LL + salt;
  s.cursor.time = 1.0 / 3.0;
  s.cursor.strain = awkward(3, salt);
  s.cursor.stage_index = 2;
  s.cursor.stage_step = 77;
  s.cursor.stage_time = -0.0;
  s.cursor.stage_strain = 0.1 + 0.2;
  s.cursor.observables_written = 41;
  s.cursor.frames_written = 5;
  s.cursor.next_observables = 0.042;
  s.cursor.next_frame = 0.05;
  s.cursor.next_checkpoint = 1e300;
  s.cursor.compress_phase = 1;
  s.dt = 1.2345678901234567e-4;
  s.t_c = 6.02e-3;
  s.rng_state = "13 42 18446744073709551615 7\n0 ";
  return s;
}

void expect_identical(const Snapshot& a, const Snapshot& b) {
  for (auto m :
       {&DiscState::x, &DiscState::y, &DiscState::vx, &DiscState::vy, &DiscState::angle,
        &DiscState::omega, &DiscState::fx, &DiscState::fy, &DiscState::torque,
        &DiscState::contact_torque, &DiscState::normal_sum, &DiscState::radius, &DiscState::mass,
        &DiscState::inertia, &DiscState::inv_mass, &DiscState::inv_inertia}) {
    EXPECT_TRUE(same_bits(a.discs.*m, b.discs.*m));
  }
  EXPECT_EQ(a.discs.blocked, b.discs.blocked);
  EXPECT_EQ(a.discs.kind, b.discs.kind);
  EXPECT_EQ(a.discs.id, b.discs.id);
  ASSERT_EQ(a.springs.size(), b.springs.size());
  for (std::size_t k = 0; k < a.springs.size(); ++k) {
    EXPECT_EQ(a.springs[k].i, b.springs[k].i);
    EXPECT_EQ(a.springs[k].j, b.springs[k].j);
    EXPECT_TRUE(same_bits(a.springs[k].xi_t, b.springs[k].xi_t));
    EXPECT_TRUE(same_bits(a.springs[k].xi_r, b.springs[k].xi_r));
    EXPECT_EQ(a.springs[k].sliding, b.springs[k].sliding);
    EXPECT_EQ(a.springs[k].rolling_sliding, b.springs[k].rolling_sliding);
  }
  EXPECT_EQ(std::memcmp(&a.cell, &b.cell, sizeof(CellState)), 0);
  EXPECT_EQ(a.cursor.step, b.cursor.step);
  EXPECT_TRUE(same_bits(a.cursor.time, b.cursor.time));
  EXPECT_TRUE(same_bits(a.cursor.strain, b.cursor.strain));
  EXPECT_EQ(a.cursor.stage_index, b.cursor.stage_index);
  EXPECT_EQ(a.cursor.stage_step, b.cursor.stage_step);
  EXPECT_TRUE(same_bits(a.cursor.stage_time, b.cursor.stage_time));
  EXPECT_TRUE(same_bits(a.cursor.stage_strain, b.cursor.stage_strain));
  EXPECT_EQ(a.cursor.observables_written, b.cursor.observables_written);
  EXPECT_EQ(a.cursor.frames_written, b.cursor.frames_written);
  EXPECT_TRUE(same_bits(a.cursor.next_observables, b.cursor.next_observables));
  EXPECT_TRUE(same_bits(a.cursor.next_frame, b.cursor.next_frame));
  EXPECT_TRUE(same_bits(a.cursor.next_checkpoint, b.cursor.next_checkpoint));
  EXPECT_EQ(a.cursor.compress_phase, b.cursor.compress_phase);
  EXPECT_TRUE(same_bits(a.dt, b.dt));
  EXPECT_TRUE(same_bits(a.t_c, b.t_c));
  EXPECT_EQ(a.rng_state, b.rng_state);
}

TEST(Checkpoint, EveryFieldRoundTripsBitForBit) {
  TempDir dir;
  const std::string path = dir.file("run.h5.ckpt");
  const Snapshot s = make_snapshot(11, 3);
  write_checkpoint(path, s, R"({"name": "ckpt-test"})");
  std::string scene;
  const Snapshot back = read_checkpoint(path, &scene);
  expect_identical(s, back);
  EXPECT_EQ(scene, R"({"name": "ckpt-test"})");
  EXPECT_FALSE(std::filesystem::exists(checkpoint_temp_path(path)));
}

TEST(Checkpoint, EmptyArraysAndNoSpringsRoundTrip) {
  TempDir dir;
  const std::string path = dir.file("empty.ckpt");
  Snapshot s = make_snapshot(0, 1);
  s.discs.fx.clear();
  write_checkpoint(path, s, "{}");
  expect_identical(s, read_checkpoint(path));
}

TEST(Checkpoint, ReplacingKeepsTheLatest) {
  TempDir dir;
  const std::string path = dir.file("r.ckpt");
  write_checkpoint(path, make_snapshot(5, 1), "{}");
  const Snapshot second = make_snapshot(6, 2);
  write_checkpoint(path, second, "{}");
  expect_identical(second, read_checkpoint(path));
}

TEST(Checkpoint, AFailedWriteLeavesThePreviousIntact) {
  TempDir dir;
  const std::string path = dir.file("keep.ckpt");
  const Snapshot first = make_snapshot(5, 1);
  write_checkpoint(path, first, "{}");
  // A directory where the temporary goes makes the next write fail before the rename.
  std::filesystem::create_directory(checkpoint_temp_path(path));
  try {
    write_checkpoint(path, make_snapshot(9, 4), "{}");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(checkpoint_temp_path(path)), std::string::npos)
        << e.what();
  }
  expect_identical(first, read_checkpoint(path));
}

TEST(Checkpoint, ContactForceStateRoundTripsExactlyAndIsOptional) {
  TempDir dir;
  const std::string path = dir.file("forces.ckpt");
  const Snapshot s = make_snapshot(4, 2);
  write_checkpoint(path, s, "{}");
  EXPECT_FALSE(read_checkpoint_contact_forces(path)) << "none written: none read";

  ContactForceState st;
  st.items_per_chunk = 4;
  const std::size_t n = 3, kinds = ContactForceState::kKinds;
  for (std::size_t k = 0; k < n; ++k) {
    st.strain_begin.push_back(awkward(k, 1));
    st.strain_end.push_back(awkward(k, 2));
    st.items.push_back(static_cast<std::int64_t>(k + 1));
  }
  for (std::size_t k = 0; k < n * kinds * ContactForceState::kBins; ++k)
    st.counts.push_back(static_cast<std::int64_t>(k * 7919 % 1000003) + (std::int64_t{1} << 40));
  for (std::size_t k = 0; k < n * kinds; ++k) {
    st.totals.push_back(std::int64_t{1} << 50);
    st.records.push_back(static_cast<std::int64_t>(k));
    st.zero_records.push_back(static_cast<std::int64_t>(n * kinds - k));
  }
  write_checkpoint(path, s, "{}", &st);
  const auto back = read_checkpoint_contact_forces(path);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->items_per_chunk, st.items_per_chunk);
  EXPECT_TRUE(same_bits(back->strain_begin, st.strain_begin));
  EXPECT_TRUE(same_bits(back->strain_end, st.strain_end));
  EXPECT_EQ(*back, st);
  expect_identical(s, read_checkpoint(path));  // the snapshot is untouched by it

  // No chunks yet (a checkpoint before the first shear output) is a state too.
  const ContactForceState none;
  write_checkpoint(path, s, "{}", &none);
  const auto empty = read_checkpoint_contact_forces(path);
  ASSERT_TRUE(empty);
  EXPECT_EQ(*empty, ContactForceState{});
}

TEST(Checkpoint, ATrajectoryIsNotACheckpoint) {
  TempDir dir;
  const std::string path = dir.file("t.h5");
  { TrajectoryWriter w(path, make_header(3, BoundaryType::periodic, OutputFields{})); }
  try {
    read_checkpoint(path);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("is a trajectory, not a checkpoint"), std::string::npos)
        << e.what();
  }
}

TEST(Checkpoint, DescribeSaysWhatItHolds) {
  TempDir dir;
  const std::string path = dir.file("d.ckpt");
  write_checkpoint(path, make_snapshot(6, 1), R"({"name": "described"})");
  const std::string text = describe_file(path);
  EXPECT_NE(text.find("shearcell checkpoint"), std::string::npos) << text;
  EXPECT_NE(text.find("described"), std::string::npos) << text;
  EXPECT_NE(text.find("springs:      12"), std::string::npos) << text;
  EXPECT_NE(text.find("no contact-force histograms"), std::string::npos) << text;
}

}  // namespace
}  // namespace shearcell::io

// The trajectory file, read back with the plain HDF5 C API: exact values, H5MD paths,
// resume truncation, and the packing read from a frame.
#include <gtest/gtest.h>

#include <cstring>
#include <optional>

#include "io_fixtures.h"
#include "shearcell/io/checkpoint_file.h"
#include "shearcell/io/stored_frame.h"
#include "shearcell/io/trajectory_writer.h"

namespace shearcell::io {
namespace {

using namespace shearcell::io::testing;

std::vector<ContactForce> make_contacts(std::size_t count, int salt) {
  std::vector<ContactForce> c(count);
  for (std::size_t k = 0; k < count; ++k) {
    c[k].i = static_cast<std::int32_t>(k);
    c[k].j = static_cast<std::int32_t>(k + 1 + static_cast<std::size_t>(salt));
    c[k].normal_force = awkward(k, salt);
    c[k].tangential_force = awkward(k, salt + 1);
    c[k].rolling_torque = awkward(k, salt + 2);
    c[k].sliding = static_cast<std::uint8_t>((k + static_cast<std::size_t>(salt)) % 2);
  }
  return c;
}

struct Written {
  std::vector<DiscState> discs;
  std::vector<CellState> cells;
  std::vector<std::vector<ContactForce>> contacts;
  std::vector<ObservableRecord> records;
};

Written write_run(const std::string& path, std::size_t n, int frames, int records,
                  BoundaryType boundary = BoundaryType::lees_edwards,
                  OutputFields fields = all_fields()) {
  Written w;
  TrajectoryWriter writer(path, make_header(static_cast<std::int64_t>(n), boundary, fields));
  int r = 0;
  for (int f = 0; f < frames; ++f) {
    w.discs.push_back(make_discs(n, f));
    w.cells.push_back(make_cell(f));
    w.contacts.push_back(make_contacts(static_cast<std::size_t>(3 + f), f));
    Frame frame{f, 10 * f, 0.25 * f, w.discs.back(), w.cells.back(), &w.contacts.back()};
    writer.write_frame(frame);
    for (int k = 0; k < records / frames; ++k) {
      w.records.push_back(make_record(r++));
      writer.write_observables(w.records.back());
    }
  }
  writer.close();
  return w;
}

TEST(TrajectoryWriter, EveryFrameFieldRoundTripsExactly) {
  TempDir dir;
  const std::string path = dir.file("t.h5");
  const std::size_t n = 7;
  const Written w = write_run(path, n, 4, 12);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const std::string pd = "/particles/discs/";
  const auto pos = read_dataset<double>(f, pd + "position/value", H5T_NATIVE_DOUBLE);
  const auto vel = read_dataset<double>(f, pd + "velocity/value", H5T_NATIVE_DOUBLE);
  const auto frc = read_dataset<double>(f, pd + "force/value", H5T_NATIVE_DOUBLE);
  const auto ang = read_dataset<double>(f, pd + "angle/value", H5T_NATIVE_DOUBLE);
  const auto om = read_dataset<double>(f, pd + "angular_velocity/value", H5T_NATIVE_DOUBLE);
  const auto tq = read_dataset<double>(f, pd + "torque/value", H5T_NATIVE_DOUBLE);
  const auto blocked = read_dataset<std::uint8_t>(f, pd + "blocked/value", H5T_NATIVE_UINT8);
  ASSERT_EQ(pos.size(), 4 * n * 2);
  ASSERT_EQ(blocked.size(), 4 * n);
  ASSERT_EQ(tq.size(), 4 * n);
  for (std::size_t t = 0; t < 4; ++t) {
    const DiscState& d = w.discs[t];
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_TRUE(same_bits(pos[(t * n + i) * 2], d.x[i]));
      EXPECT_TRUE(same_bits(pos[(t * n + i) * 2 + 1], d.y[i]));
      EXPECT_TRUE(same_bits(vel[(t * n + i) * 2], d.vx[i]));
      EXPECT_TRUE(same_bits(vel[(t * n + i) * 2 + 1], d.vy[i]));
      EXPECT_TRUE(same_bits(frc[(t * n + i) * 2], d.fx[i]));
      EXPECT_TRUE(same_bits(frc[(t * n + i) * 2 + 1], d.fy[i]));
      EXPECT_TRUE(same_bits(ang[t * n + i], d.angle[i]));
      EXPECT_TRUE(same_bits(om[t * n + i], d.omega[i]));
      EXPECT_TRUE(same_bits(tq[t * n + i], d.torque[i]));
      EXPECT_EQ(blocked[t * n + i], d.blocked[i]);
    }
  }
  EXPECT_EQ(read_dataset<std::int64_t>(f, pd + "position/step", H5T_NATIVE_INT64),
            (std::vector<std::int64_t>{0, 10, 20, 30}));
  EXPECT_EQ(read_dataset<double>(f, pd + "velocity/time", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0, 0.25, 0.5, 0.75}));
  EXPECT_TRUE(
      same_bits(read_dataset<double>(f, pd + "radius", H5T_NATIVE_DOUBLE), w.discs[0].radius));
  EXPECT_TRUE(same_bits(read_dataset<double>(f, pd + "mass", H5T_NATIVE_DOUBLE), w.discs[0].mass));
  EXPECT_EQ(read_dataset<std::int64_t>(f, pd + "id", H5T_NATIVE_INT64), w.discs[0].id);
  const auto kind = read_dataset<std::int32_t>(f, pd + "kind", H5T_NATIVE_INT32);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(kind[i], static_cast<int>(w.discs[0].kind[i]));
  // Lees-Edwards: box offset and time-dependent edges, one row per frame.
  const auto off = read_dataset<double>(f, pd + "box/offset/value", H5T_NATIVE_DOUBLE);
  const auto edges = read_dataset<double>(f, pd + "box/edges/value", H5T_NATIVE_DOUBLE);
  ASSERT_EQ(off.size(), 4u);
  ASSERT_EQ(edges.size(), 8u);
  for (std::size_t t = 0; t < 4; ++t) {
    EXPECT_TRUE(same_bits(off[t], w.cells[t].le_offset));
    EXPECT_TRUE(same_bits(edges[2 * t], w.cells[t].lx));
    EXPECT_TRUE(same_bits(edges[2 * t + 1], w.cells[t].ly));
  }
  H5Fclose(f);
}

TEST(TrajectoryWriter, ContactsAreCompressedSparseRows) {
  TempDir dir;
  const std::string path = dir.file("c.h5");
  const Written w = write_run(path, 9, 3, 3);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const auto offset = read_dataset<std::int64_t>(f, "/contacts/offset", H5T_NATIVE_INT64);
  EXPECT_EQ(offset, (std::vector<std::int64_t>{0, 3, 7, 12}));
  const auto pair = read_dataset<std::int32_t>(f, "/contacts/pair", H5T_NATIVE_INT32);
  const auto fn = read_dataset<double>(f, "/contacts/normal_force", H5T_NATIVE_DOUBLE);
  const auto ft = read_dataset<double>(f, "/contacts/tangential_force", H5T_NATIVE_DOUBLE);
  const auto tr = read_dataset<double>(f, "/contacts/rolling_torque", H5T_NATIVE_DOUBLE);
  const auto sl = read_dataset<std::uint8_t>(f, "/contacts/sliding", H5T_NATIVE_UINT8);
  ASSERT_EQ(pair.size(), 24u);
  std::size_t row = 0;
  for (const auto& frame : w.contacts) {
    for (const ContactForce& c : frame) {
      EXPECT_EQ(pair[2 * row], c.i);
      EXPECT_EQ(pair[2 * row + 1], c.j);
      EXPECT_TRUE(same_bits(fn[row], c.normal_force));
      EXPECT_TRUE(same_bits(ft[row], c.tangential_force));
      EXPECT_TRUE(same_bits(tr[row], c.rolling_torque));
      EXPECT_EQ(sl[row], c.sliding);
      ++row;
    }
  }
  EXPECT_EQ(read_dataset<std::int64_t>(f, "/contacts/step", H5T_NATIVE_INT64),
            (std::vector<std::int64_t>{0, 10, 20}));
  H5Fclose(f);
}

TEST(TrajectoryWriter, EveryObservableRoundTripsExactly) {
  TempDir dir;
  const std::string path = dir.file("o.h5");
  const Written w = write_run(path, 4, 2, 150);  // more than one batch
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const std::size_t m = w.records.size();
  std::size_t s = 0;
  ObservableRecord{}.for_each_scalar([&](const char* name, double) {
    const auto v =
        read_dataset<double>(f, std::string("/observables/") + name + "/value", H5T_NATIVE_DOUBLE);
    ASSERT_EQ(v.size(), m) << name;
    for (std::size_t r = 0; r < m; ++r) {
      std::size_t k = 0;
      w.records[r].for_each_scalar([&](const char*, double x) {
        if (k++ == s) {
          EXPECT_TRUE(same_bits(v[r], x)) << name << " record " << r;
        }
      });
    }
    EXPECT_EQ(read_dataset<std::int64_t>(f, std::string("/observables/") + name + "/step",
                                         H5T_NATIVE_INT64)
                  .size(),
              m);
    ++s;
  });
  const auto stress = read_dataset<double>(f, "/observables/stress/value", H5T_NATIVE_DOUBLE);
  ASSERT_EQ(stress.size(), 4 * m);
  for (std::size_t r = 0; r < m; ++r) {
    EXPECT_TRUE(same_bits(stress[4 * r + 1], w.records[r].stress[0][1]));
    EXPECT_TRUE(same_bits(stress[4 * r + 2], w.records[r].stress[1][0]));
  }
  EXPECT_EQ(dataset_shape(f, "/observables/fabric/value"), (std::vector<hsize_t>{m, 2, 2}));
  const auto stage =
      read_dataset<std::int32_t>(f, "/observables/stage_index/value", H5T_NATIVE_INT32);
  const auto step =
      read_dataset<std::int64_t>(f, "/observables/stage_index/step", H5T_NATIVE_INT64);
  ASSERT_EQ(stage.size(), m);
  for (std::size_t r = 0; r < m; ++r) {
    EXPECT_EQ(stage[r], w.records[r].stage_index);
    EXPECT_EQ(step[r], w.records[r].step);
  }
  H5Fclose(f);
  // and through our reader
  const auto back = read_trajectory_observables(path);
  ASSERT_EQ(back.size(), m);
  EXPECT_TRUE(same_bits(back[77].mu_star, w.records[77].mu_star));
  EXPECT_TRUE(same_bits(back[77].fabric[1][1], w.records[77].fabric[1][1]));
}

TEST(TrajectoryWriter, OnlyAskedFieldsAreWritten) {
  TempDir dir;
  const std::string path = dir.file("few.h5");
  OutputFields fields;
  fields.velocity = fields.angle = fields.angular_velocity = false;
  write_run(path, 5, 2, 2, BoundaryType::walls, fields);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* absent :
       {"/particles/discs/velocity", "/particles/discs/angle", "/particles/discs/force",
        "/particles/discs/torque", "/particles/discs/blocked", "/contacts",
        "/particles/discs/box/offset"}) {
    EXPECT_LE(H5Lexists(f, absent, H5P_DEFAULT), 0) << absent;
  }
  EXPECT_GT(H5Lexists(f, "/particles/discs/position", H5P_DEFAULT), 0);
  H5Fclose(f);
}

// What GET /v1/jobs/{id}/frames/{k} serves: one frame with its blocked flags, its own
// contacts (the CSR rows of that frame only) and the strain of its observable record.
TEST(StoredFrame, ReadsOneFrameWithItsContactsAndBlockedFlags) {
  TempDir dir;
  const std::string path = dir.file("s.h5");
  const std::size_t n = 6;
  const Written w = write_run(path, n, 4, 12);
  for (const std::int64_t k : {std::int64_t{2}, std::int64_t{-1}}) {
    const StoredFrame f = read_stored_frame(path, k);
    const std::size_t t = k < 0 ? 3 : static_cast<std::size_t>(k);
    EXPECT_EQ(f.index, static_cast<std::int64_t>(t));
    EXPECT_EQ(f.frame_count, 4);
    EXPECT_EQ(f.step, static_cast<std::int64_t>(10 * t));
    EXPECT_TRUE(f.has_blocked);
    EXPECT_EQ(f.snapshot.discs.blocked, w.discs[t].blocked);
    EXPECT_TRUE(same_bits(f.snapshot.discs.x, w.discs[t].x));
    EXPECT_TRUE(same_bits(f.snapshot.discs.omega, w.discs[t].omega));
    EXPECT_TRUE(same_bits(f.snapshot.cell.le_offset, w.cells[t].le_offset));
    ASSERT_TRUE(f.contacts.has_value());
    const auto& want = w.contacts[t];
    ASSERT_EQ(f.contacts->i.size(), want.size());
    for (std::size_t c = 0; c < want.size(); ++c) {
      EXPECT_EQ(f.contacts->i[c], want[c].i);
      EXPECT_EQ(f.contacts->j[c], want[c].j);
      EXPECT_TRUE(same_bits(f.contacts->normal_force[c], want[c].normal_force));
      EXPECT_TRUE(same_bits(f.contacts->tangential_force[c], want[c].tangential_force));
      EXPECT_EQ(f.contacts->sliding[c], want[c].sliding);
    }
    // Records are at steps 0, 100, ...: frames at steps 0-30 take the first one's strain.
    ASSERT_TRUE(f.strain.has_value());
    EXPECT_TRUE(same_bits(*f.strain, w.records[0].strain));
    EXPECT_EQ(f.strain_step, 0);
  }
  for (const std::int64_t k : {std::int64_t{4}, std::int64_t{-5}}) {
    try {
      read_stored_frame(path, k);
      ADD_FAILURE() << "frame " << k << " was read";
    } catch (const FrameOutOfRange& e) {
      EXPECT_EQ(e.frame_count, 4);
      EXPECT_NE(std::string(e.what()).find("holds 4 frames (0 .. 3, or -1 for the latest)"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(StoredFrame, AFileWithoutContactsOrOmegaHasNeither) {
  TempDir dir;
  const std::string path = dir.file("few.h5");
  OutputFields fields;
  fields.angular_velocity = false;
  write_run(path, 5, 2, 2, BoundaryType::walls, fields);
  const StoredFrame f = read_stored_frame(path, -1);
  EXPECT_FALSE(f.contacts.has_value());
  EXPECT_FALSE(f.has_blocked);
  EXPECT_EQ(f.index, 1);
}

TEST(TrajectoryWriter, ResumeTruncatesToTheCheckpointCounts) {
  TempDir dir;
  const std::string path = dir.file("r.h5");
  const Written w = write_run(path, 6, 5, 20);
  {
    auto writer = TrajectoryWriter::reopen_for_resume(path, 3, 9);
    EXPECT_EQ(writer->frames_written(), 3);
    EXPECT_EQ(writer->observables_written(), 9);
    // the resumed run writes frame 3 again, identical to the first time
    Frame frame{3, 30, 0.75, w.discs[3], w.cells[3], &w.contacts[3]};
    writer->write_frame(frame);
    writer->write_observables(w.records[9]);
    writer->close();
  }
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(dataset_shape(f, "/particles/discs/position/value"), (std::vector<hsize_t>{4, 6, 2}));
  EXPECT_EQ(read_dataset<std::int64_t>(f, "/particles/discs/position/step", H5T_NATIVE_INT64),
            (std::vector<std::int64_t>{0, 10, 20, 30}));
  EXPECT_EQ(dataset_shape(f, "/observables/p/value"), (std::vector<hsize_t>{10}));
  EXPECT_EQ(read_dataset<std::int64_t>(f, "/contacts/offset", H5T_NATIVE_INT64),
            (std::vector<std::int64_t>{0, 3, 7, 12, 18}));
  EXPECT_EQ(dataset_shape(f, "/contacts/pair"), (std::vector<hsize_t>{18, 2}));
  const auto pos = read_dataset<double>(f, "/particles/discs/position/value", H5T_NATIVE_DOUBLE);
  EXPECT_TRUE(same_bits(pos[3 * 12 + 2 * 5 + 1], w.discs[3].y[5]));
  H5Fclose(f);
}

TEST(TrajectoryWriter, ResumeRefusesAFileShorterThanTheCheckpoint) {
  TempDir dir;
  const std::string path = dir.file("short.h5");
  write_run(path, 3, 2, 2);
  try {
    TrajectoryWriter::reopen_for_resume(path, 5, 1);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint expects 5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

TEST(TrajectoryWriter, FrameReadsBackAsAPacking) {
  TempDir dir;
  const std::string path = dir.file("p.h5");
  const Written w = write_run(path, 8, 3, 3);
  const Snapshot last = read_trajectory_frame(path, -1);
  EXPECT_TRUE(same_bits(last.discs.x, w.discs[2].x));
  EXPECT_TRUE(same_bits(last.discs.vy, w.discs[2].vy));
  EXPECT_TRUE(same_bits(last.discs.omega, w.discs[2].omega));
  EXPECT_TRUE(same_bits(last.discs.radius, w.discs[0].radius));
  EXPECT_EQ(last.discs.id, w.discs[0].id);
  EXPECT_EQ(last.discs.kind, w.discs[0].kind);
  EXPECT_TRUE(same_bits(last.cell.top_y, w.cells[2].top_y));
  EXPECT_TRUE(same_bits(last.cell.le_offset, w.cells[2].le_offset));
  EXPECT_TRUE(last.springs.empty());
  EXPECT_EQ(last.dt, 1e-3);
  const Snapshot first = read_trajectory_frame(path, 0);
  EXPECT_TRUE(same_bits(first.discs.angle, w.discs[0].angle));
  EXPECT_THROW(read_trajectory_frame(path, 3), IoError);
}

TEST(TrajectoryWriter, DescribeSummarisesTheFile) {
  TempDir dir;
  const std::string path = dir.file("d.h5");
  write_run(path, 8, 3, 30);
  const std::string text = describe_file(path);
  EXPECT_NE(text.find("shearcell trajectory"), std::string::npos) << text;
  EXPECT_NE(text.find("io-test"), std::string::npos) << text;
  EXPECT_NE(text.find("frames:       3"), std::string::npos) << text;
  EXPECT_NE(text.find("30 records"), std::string::npos) << text;
  EXPECT_NE(text.find("test-version"), std::string::npos) << text;
}

TEST(TrajectoryWriter, LargeSceneTextIsStoredVerbatim) {
  TempDir dir;
  const std::string path = dir.file("big.h5");
  auto h = make_header(2, BoundaryType::periodic, OutputFields{});
  h.scene_json = "{\"name\": \"big\", \"pad\": \"" + std::string(300000, 'x') + "\"}";
  { TrajectoryWriter w(path, h); }
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t a = H5Aopen_by_name(f, "/parameters", "scene", H5P_DEFAULT, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  char* p = nullptr;
  ASSERT_GE(H5Aread(a, t, &p), 0);
  EXPECT_EQ(std::string(p), h.scene_json);
  H5free_memory(p);
  H5Tclose(t);
  H5Aclose(a);
  H5Fclose(f);
}

/// The "unit" attribute of a dataset, or nullopt when it has none.
std::optional<std::string> unit_of(hid_t f, const std::string& dataset) {
  if (H5Aexists_by_name(f, dataset.c_str(), "unit", H5P_DEFAULT) <= 0) return std::nullopt;
  const hid_t a = H5Aopen_by_name(f, dataset.c_str(), "unit", H5P_DEFAULT, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  std::string text;
  if (H5Tis_variable_str(t) > 0) {
    char* p = nullptr;
    if (H5Aread(a, t, &p) >= 0 && p) text = p;
    H5free_memory(p);
  } else {
    text.resize(H5Tget_size(t));
    H5Aread(a, t, text.data());
    text.resize(std::strlen(text.c_str()));
  }
  H5Tclose(t);
  H5Aclose(a);
  return text;
}

// The observable table (observables.h) is the one list of units: every row names one
// (a row added without it fails here), and the writer stores exactly that, no attribute
// for dimensionless values (trajectory.md's layout).
TEST(TrajectoryWriter, ObservableUnitsComeFromTheObservableTable) {
  TempDir dir;
  const std::string path = dir.file("units.h5");
  write_run(path, 4, 1, 3);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  std::size_t with_unit = 0;
  const auto check = [&](const char* name, const char* unit) {
    ASSERT_NE(unit, nullptr) << name << " has no unit in the observable table";
    const auto stored = unit_of(f, std::string("/observables/") + name + "/value");
    if (*unit == '\0') {
      EXPECT_FALSE(stored) << name << " is dimensionless but stores unit " << stored.value_or("");
    } else {
      ++with_unit;
      EXPECT_EQ(stored, std::optional<std::string>(unit)) << name;
    }
  };
  for (const auto& o : kScalarObservables) check(o.name, o.unit);
  for (const auto& o : kTensorObservables) check(o.name, o.unit);
  EXPECT_EQ(with_unit, 9u) << "p, q, stress_antisymmetric, the two energies, mean_abs_omega, "
                              "wall_gap, stress and stress_kinetic carry scene units";
  EXPECT_FALSE(unit_of(f, "/observables/stage_index/value"));
  EXPECT_EQ(unit_of(f, "/observables/p/time"), std::optional<std::string>("scene units"));
  H5Fclose(f);
}

}  // namespace
}  // namespace shearcell::io

// Every failure is an IoError whose message names the file and says what went wrong.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "io_fixtures.h"
#include "shearcell/io/checkpoint_file.h"

namespace shearcell::io {
namespace {

using namespace shearcell::io::testing;

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const IoError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

void expect_message(const std::string& msg, const std::string& path, const std::string& reason) {
  if (std::getenv("SHEARCELL_PRINT_MESSAGES")) std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find(reason), std::string::npos) << msg;
}

TEST(IoErrors, MissingFile) {
  TempDir dir;
  const std::string path = dir.file("nope.h5");
  expect_message(error_of([&] { describe_file(path); }), path, "does not exist");
  expect_message(error_of([&] { read_checkpoint(path); }), path, "does not exist");
  expect_message(error_of([&] { read_trajectory_frame(path, -1); }), path, "does not exist");
  expect_message(error_of([&] { TrajectoryWriter::reopen_for_resume(path, 0, 0); }), path,
                 "does not exist");
}

TEST(IoErrors, NotAnHdf5File) {
  TempDir dir;
  const std::string path = dir.file("scene.json");
  std::ofstream(path) << "{\"name\": \"not hdf5\"}\n";
  expect_message(error_of([&] { describe_file(path); }), path, "not an HDF5 file");
  expect_message(error_of([&] { read_checkpoint(path); }), path, "not an HDF5 file");
}

TEST(IoErrors, ForeignHdf5File) {
  TempDir dir;
  const std::string path = dir.file("other.h5");
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Gclose(H5Gcreate2(f, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Fclose(f);
  expect_message(error_of([&] { describe_file(path); }), path, "not a shearcell");
  expect_message(error_of([&] { read_checkpoint(path); }), path, "not a shearcell checkpoint");
  expect_message(error_of([&] { read_trajectory_frame(path, 0); }), path,
                 "not a shearcell trajectory");
}

TEST(IoErrors, TruncatedFile) {
  TempDir dir;
  const std::string path = dir.file("cut.h5");
  {
    TrajectoryWriter w(path, make_header(64, BoundaryType::walls, all_fields()));
    const DiscState d = make_discs(64, 1);
    const CellState c = make_cell(1);
    for (int k = 0; k < 5; ++k) w.write_frame(Frame{k, k, 0.1 * k, d, c, nullptr});
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  const std::string msg = error_of([&] { describe_file(path); });
  expect_message(msg, path, "truncated or corrupt");
}

TEST(IoErrors, GarbageAfterTheSignature) {
  TempDir dir;
  const std::string path = dir.file("bad.ckpt");
  write_checkpoint(path, Snapshot{}, "{}");
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(64);
    const std::string junk(512, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const std::string msg = error_of([&] { read_checkpoint(path); });
  if (std::getenv("SHEARCELL_PRINT_MESSAGES")) std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot"), std::string::npos) << msg;
}

TEST(IoErrors, MissingOrUnwritableDirectory) {
  const std::string missing = "/nonexistent-shearcell-dir/run.h5";
  expect_message(
      error_of([&] { TrajectoryWriter(missing, make_header(2, BoundaryType::walls, {})); }),
      missing, "does not exist");
  expect_message(error_of([&] { write_checkpoint("/nonexistent-shearcell-dir/c", {}, "{}"); }),
                 "/nonexistent-shearcell-dir/c", "does not exist");
  // A file where a directory is expected fails for root too.
  TempDir dir;
  const std::string file = dir.file("plain");
  std::ofstream(file) << "x";
  expect_message(error_of([&] {
                   TrajectoryWriter(file + "/run.h5", make_header(2, BoundaryType::walls, {}));
                 }),
                 file + "/run.h5", "not a directory");
  // Permissions stop everyone but root; /proc stops root as well.
  const std::string proc = "/proc/run.h5";
  const std::string msg =
      error_of([&] { TrajectoryWriter(proc, make_header(2, BoundaryType::walls, {})); });
  if (std::getenv("SHEARCELL_PRINT_MESSAGES")) std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find(proc), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot create"), std::string::npos) << msg;
}

TEST(IoErrors, ReadOnlyDirectory) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes anywhere; /proc covers it above";
  TempDir dir;
  const std::filesystem::path ro = dir.path() / "ro";
  std::filesystem::create_directory(ro);
  std::filesystem::permissions(
      ro, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  const std::string path = (ro / "run.h5").string();
  expect_message(error_of([&] { TrajectoryWriter(path, make_header(2, BoundaryType::walls, {})); }),
                 path, "is not writable");
  expect_message(error_of([&] { write_checkpoint((ro / "c.ckpt").string(), {}, "{}"); }),
                 (ro / "c.ckpt").string(), "is not writable");
  std::filesystem::permissions(ro, std::filesystem::perms::owner_all);
}

TEST(IoErrors, DiskFull) {
  // /dev/full fails every write with ENOSPC, as a full disk does.
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string msg =
      error_of([&] { TrajectoryWriter("/dev/full", make_header(2, BoundaryType::walls, {})); });
  if (std::getenv("SHEARCELL_PRINT_MESSAGES")) std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find("/dev/full"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot"), std::string::npos) << msg;
}

TEST(IoErrors, ADirectoryIsNotAFile) {
  TempDir dir;
  expect_message(error_of([&] { describe_file(dir.path().string()); }), dir.path().string(),
                 "is a directory");
}

}  // namespace
}  // namespace shearcell::io

// A writer killed with SIGKILL leaves a trajectory readable up to its last completed
// frame: the helper reports each frame after write_frame returned, we kill it mid-loop.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "io_fixtures.h"
#include "shearcell/io/checkpoint_file.h"

namespace shearcell::io {
namespace {

using namespace shearcell::io::testing;

TEST(KillAndRead, FramesReportedBeforeSigkillAreComplete) {
  TempDir dir;
  const std::string path = dir.file("killed.h5");
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    execl(SHEARCELL_FRAME_WRITER_HELPER, SHEARCELL_FRAME_WRITER_HELPER, path.c_str(),
          "lees_edwards", "0", "200", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  FILE* lines = fdopen(out[0], "r");
  long reported = -1;
  char line[128];
  while (reported < 40 && std::fgets(line, sizeof line, lines)) {
    std::sscanf(line, "frame %ld", &reported);
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  std::fclose(lines);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the helper ended on its own";
  ASSERT_GE(reported, 40);
  const long complete = reported + 1;

  // Our reader, and the plain C API with SWMR reading (a killed writer leaves the
  // superblock marked open, exactly as a live one does).
  const std::string text = describe_file(path);
  EXPECT_NE(text.find("was not closed"), std::string::npos) << text;
  const Snapshot last = read_trajectory_frame(path, -1);
  EXPECT_EQ(last.discs.size(), 200u);

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const auto steps =
      read_dataset<std::int64_t>(f, "/particles/discs/position/step", H5T_NATIVE_INT64);
  const auto pos = read_dataset<double>(f, "/particles/discs/position/value", H5T_NATIVE_DOUBLE);
  ASSERT_GE(static_cast<long>(steps.size()), complete);
  ASSERT_GE(static_cast<long>(pos.size() / 400), complete);
  for (long k = 0; k < complete; ++k) {
    EXPECT_EQ(steps[static_cast<std::size_t>(k)], 100 * k);
    const DiscState expect = make_discs(200, static_cast<int>(k % 1000));
    for (std::size_t i = 0; i < 200; i += 37) {
      ASSERT_TRUE(same_bits(pos[static_cast<std::size_t>(k) * 400 + 2 * i], expect.x[i]))
          << "frame " << k << " disc " << i;
    }
  }
  H5Fclose(f);

  // And the writer can take it up again (as a resume after a crash does).
  auto writer = TrajectoryWriter::reopen_for_resume(path, complete, 3 * complete);
  EXPECT_EQ(writer->frames_written(), complete);
  writer->close();
  const hid_t g = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(g, 0) << "after a clean close a plain reader opens it again";
  H5Fclose(g);
}

// A resume reopens the file for writing (H5Fopen, outside SWMR) before it starts SWMR
// writing; a SIGKILL in between leaves the superblock marked "open for writing" without
// the SWMR mark, and then no reader opens the file, not even a SWMR one. The daemon's next
// resume read the file back first and failed the job "internal" (found by
// tests/reliability/crash_consistency.py). clear_open_mark makes it readable again.
TEST(KillAndRead, AWriterKilledWhileReopeningLeavesAFileTheResumeCanRead) {
  TempDir dir;
  const std::string path = dir.file("reopened.h5");
  const pid_t writer = fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) {
    execl(SHEARCELL_FRAME_WRITER_HELPER, SHEARCELL_FRAME_WRITER_HELPER, path.c_str(),
          "lees_edwards", "5", "16", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(writer, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const pid_t reopener = fork();
  ASSERT_GE(reopener, 0);
  if (reopener == 0) {
    // What reopen_for_resume does first; then the process dies before start_swmr_write.
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl);
    _exit(f >= 0 ? 0 : 1);
  }
  waitpid(reopener, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_THROW(read_trajectory_frame(path, -1), IoError) << "the mark is not set: no test";

  TrajectoryWriter::clear_open_mark(path);
  const Snapshot last = read_trajectory_frame(path, -1);
  EXPECT_EQ(last.discs.size(), 16u);
  auto resumed = TrajectoryWriter::reopen_for_resume(path, 5, 0);
  EXPECT_EQ(resumed->frames_written(), 5);
  resumed->close();
}

}  // namespace
}  // namespace shearcell::io

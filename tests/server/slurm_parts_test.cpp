// The Slurm executor's parts that need no cluster: its options (bad combinations are
// refused with a message naming the option), the parsing of squeue's output and the
// state classification, and the node event file as the daemon reads it while the node
// is still writing (a half-written line waits for the next read).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "shearcell/server/node_run_files.h"
#include "shearcell/server/server_config.h"
#include "shearcell/server/slurm_cli.h"

namespace shearcell::server {
namespace {

ParsedCommandLine parse(std::vector<std::string> args) {
  return parse_command_line(args, 2);
}

TEST(SlurmOptions, SlurmNeedsASharedDirWhichBecomesTheStore) {
  auto p = parse({"--executor", "slurm"});
  ASSERT_FALSE(p.config);
  EXPECT_NE(p.message.find("needs --shared-dir"), std::string::npos) << p.message;
  p = parse({"--executor", "slurm", "--shared-dir", "/shared/sc", "--slurm-partition", "short",
             "--slurm-account", "proj-1", "--slurm-time-limit", "2-00:30:00", "--slurm-poll-s",
             "0.5", "--workers", "64"});
  ASSERT_TRUE(p.config) << p.message;
  EXPECT_EQ(p.config->data_dir, "/shared/sc");
  EXPECT_EQ(p.config->slurm.partition, "short");
  EXPECT_EQ(p.config->slurm.account, "proj-1");
  EXPECT_EQ(p.config->slurm.time_limit, "2-00:30:00");
  EXPECT_DOUBLE_EQ(p.config->slurm.poll_s, 0.5);
  // The simulations run on the cluster: the local core check does not apply.
  EXPECT_EQ(p.config->workers, 64);
}

TEST(SlurmOptions, BadCombinationsAndValuesAreRefused) {
  auto p = parse({"--shared-dir", "/shared"});
  ASSERT_FALSE(p.config);
  EXPECT_EQ(p.message, "option --shared-dir needs --executor slurm");
  p = parse({"--slurm-partition=x"});
  ASSERT_FALSE(p.config);
  EXPECT_EQ(p.message, "option --slurm-partition needs --executor slurm");
  p = parse({"--executor", "slurm", "--shared-dir", "/a", "--data-dir", "/b"});
  ASSERT_FALSE(p.config);
  EXPECT_NE(p.message.find("the job store lives in --shared-dir"), std::string::npos);
  EXPECT_TRUE(parse({"--executor", "slurm", "--shared-dir", "/a", "--data-dir", "/a/"}).config);
  for (const char* bad : {"1h", "0", "-5", "1:2:3:4", ""}) {
    p = parse({"--executor", "slurm", "--shared-dir", "/a", "--slurm-time-limit", bad});
    ASSERT_FALSE(p.config) << bad;
    EXPECT_NE(p.message.find("--slurm-time-limit"), std::string::npos);
  }
  p = parse({"--executor", "pbs"});
  ASSERT_FALSE(p.config);
  EXPECT_EQ(p.message, "invalid value 'pbs' for --executor");
  p = parse({"--executor", "slurm", "--shared-dir", "/a", "--slurm-partition", "a b;rm"});
  ASSERT_FALSE(p.config);
}

TEST(SlurmCli, ParsesSqueueLinesAndArrayTasks) {
  const auto jobs = SlurmCli::parse_squeue(
      "12|RUNNING|None\n13_0|COMPLETED|None\n13_1|PENDING|Resources\ngarbage\n");
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_EQ(jobs.at("12").state, "RUNNING");
  EXPECT_EQ(jobs.at("13_1").reason, "Resources");
  EXPECT_FALSE(SlurmCli::is_final("PENDING"));
  EXPECT_FALSE(SlurmCli::is_final("COMPLETING"));  // its processes may still checkpoint
  for (const char* s : {"COMPLETED", "FAILED", "TIMEOUT", "CANCELLED", "NODE_FAIL", "OUT_OF_MEMORY",
                        "PREEMPTED", "BOOT_FAIL", "DEADLINE"})
    EXPECT_TRUE(SlurmCli::is_final(s)) << s;
}

TEST(SlurmCli, ACommandThatIsMissingOrFailsSaysSo) {
  const CommandResult missing = SlurmCli::run({"shearcell-no-such-command"});
  EXPECT_EQ(missing.exit_code, -1);
  EXPECT_NE(missing.message().find("cannot run shearcell-no-such-command"), std::string::npos);
  const CommandResult failed = SlurmCli::run({"sh", "-c", "echo oops >&2; exit 3"});
  EXPECT_EQ(failed.exit_code, 3);
  EXPECT_EQ(failed.message(), "oops");
  const CommandResult slow = SlurmCli::run({"sleep", "5"}, 0.2);
  EXPECT_EQ(slow.exit_code, -1);
  EXPECT_NE(slow.message().find("did not answer within"), std::string::npos);
}

TEST(NodeEventFile, TheReaderTakesCompleteLinesOnly) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("shearcell-node-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = NodeRunFiles::events_path(dir.string(), 1);
  NodeEventWriter writer;
  ASSERT_TRUE(writer.open(path));
  writer.append("log", {{"message", "one"}});
  NodeEventReader reader(path);
  auto events = reader.read_new();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].seq, 1);
  EXPECT_EQ(events[0].data["message"], "one");
  {
    std::ofstream half(path, std::ios::app);
    half << R"({"seq":2,"type":"log","time":"t","data":{"mess)";
  }
  EXPECT_TRUE(reader.read_new().empty());
  {
    std::ofstream rest(path, std::ios::app);
    rest << R"(age":"two"}})"
         << "\n";
  }
  events = reader.read_new();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].data["message"], "two");
  std::filesystem::remove_all(dir);
}

TEST(NodeRunFiles, TheExitRecordKeepsTheOutcome) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("shearcell-exit-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_FALSE(NodeRunFiles::read_exit(dir.string(), 1));
  RunOutcome out;
  out.kind = RunOutcome::Kind::failed;
  out.cursor.step = 1234;
  Failure f;
  f.kind = "numerical_instability";
  f.message = "non-finite";
  f.step = 1200;
  out.failure = f;
  out.summary = {{"mu_star", 0.3}};
  NodeRunFiles::write_exit(dir.string(), 2, out);
  const auto back = NodeRunFiles::read_exit(dir.string(), 2);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->kind, RunOutcome::Kind::failed);
  EXPECT_EQ(back->cursor.step, 1234);
  ASSERT_TRUE(back->failure);
  EXPECT_EQ(back->failure->kind, "numerical_instability");
  EXPECT_EQ(back->failure->step, 1200);
  EXPECT_EQ(back->summary["mu_star"], 0.3);
  std::string error;
  EXPECT_FALSE(NodeRunFiles::read_run(dir.string(), error));
  EXPECT_NE(error.find("is the shared directory mounted on this node?"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shearcell::server

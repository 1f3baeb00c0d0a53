// The command line: defaults, validation, and the limits that protect the machine.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "shearcell/server/server_config.h"

namespace shearcell::server {
namespace {

ParsedCommandLine parse(std::vector<std::string> args, unsigned cores = 2) {
  return parse_command_line(args, cores);
}

TEST(ServerConfig, DefaultsAreTheDocumentedOnes) {
  const auto p = parse({});
  ASSERT_TRUE(p.config) << p.message;
  EXPECT_EQ(p.config->bind, "127.0.0.1");
  EXPECT_EQ(p.config->port, 8080);
  EXPECT_EQ(p.config->data_dir, "./data");
  EXPECT_EQ(p.config->workers, 1);
  EXPECT_EQ(p.config->worker_nice, 10);
  EXPECT_LT(p.config->max_streams, p.config->http_threads);
}

TEST(ServerConfig, ParsesEveryOption) {
  const auto p = parse({"--port",
                        "0",
                        "--bind=0.0.0.0",
                        "--data-dir",
                        "/tmp/x",
                        "--workers",
                        "2",
                        "--threads-per-job",
                        "1",
                        "--max-queue",
                        "3",
                        "--max-particles",
                        "10",
                        "--max-steps",
                        "100",
                        "--max-body-bytes",
                        "1000",
                        "--http-threads",
                        "10",
                        "--max-streams",
                        "5",
                        "--retain-days",
                        "1.5",
                        "--max-disk",
                        "12345",
                        "--log-level",
                        "debug",
                        "--heartbeat-s",
                        "0.5"});
  ASSERT_TRUE(p.config) << p.message;
  EXPECT_EQ(p.config->port, 0);
  EXPECT_EQ(p.config->bind, "0.0.0.0");
  EXPECT_EQ(p.config->max_queue, 3u);
  EXPECT_EQ(p.config->max_streams, 5);
  EXPECT_EQ(p.config->max_disk, 12345u);
  EXPECT_DOUBLE_EQ(p.config->retain_days, 1.5);
  EXPECT_EQ(p.config->log_level, "debug");
}

TEST(ServerConfig, RefusesBadValues) {
  EXPECT_FALSE(parse({"--port", "70000"}).config);
  EXPECT_FALSE(parse({"--workers", "0"}).config);
  EXPECT_FALSE(parse({"--workers"}).config);
  EXPECT_FALSE(parse({"--max-queue", "x"}).config);
  EXPECT_FALSE(parse({"--log-level", "loud"}).config);
  EXPECT_FALSE(parse({"--frobnicate"}).config);
  EXPECT_FALSE(parse({"--worker-nice", "20"}).config);
  EXPECT_FALSE(parse({"--worker-nice", "-1"}).config);
  EXPECT_FALSE(parse({"--worker-nice", "2.5"}).config);
  EXPECT_EQ(parse({"--worker-nice", "0"}).config->worker_nice, 0);
  EXPECT_EQ(parse({"--worker-nice=19"}).config->worker_nice, 19);
  EXPECT_TRUE(parse({"--help"}).help);
}

TEST(ServerConfig, StreamCapStaysBelowThePool) {
  const auto p = parse({"--http-threads", "8", "--max-streams", "8"});
  EXPECT_FALSE(p.config);
  EXPECT_NE(p.message.find("below"), std::string::npos);
  const auto d = parse({"--http-threads", "8"});
  ASSERT_TRUE(d.config);
  EXPECT_EQ(d.config->max_streams, 4);
}

TEST(ServerConfig, WorkersTimesThreadsFitTheCores) {
  EXPECT_FALSE(parse({"--workers", "2", "--threads-per-job", "2"}, 2).config);
  EXPECT_TRUE(
      parse({"--workers", "2", "--threads-per-job", "2", "--allow-oversubscribe"}, 2).config);
  EXPECT_TRUE(parse({"--workers", "2"}, 2).config);
}

TEST(ServerConfig, TokenFileIsRead) {
  const auto path = std::filesystem::temp_directory_path() / "shearcell-token-test";
  std::ofstream(path) << "  abc123 \n";
  const auto p = parse({"--token-file", path.string()});
  ASSERT_TRUE(p.config) << p.message;
  EXPECT_EQ(p.config->token, "abc123");
  std::ofstream(path) << "\n";
  EXPECT_FALSE(parse({"--token-file", path.string()}).config);
  std::filesystem::remove(path);
  EXPECT_FALSE(parse({"--token-file", path.string()}).config);
}

}  // namespace
}  // namespace shearcell::server

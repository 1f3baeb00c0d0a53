// An in-process shearcelld on an ephemeral port with a fresh data directory, and the
// helpers the API tests share (scenes, waiting for states, problem checks).
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "shearcell/server/server_config.h"
#include "shearcell/server/service.h"

namespace shearcell::server::test {

using nlohmann::json;

inline json load_scene(const std::string& name = "small.json") {
  std::ifstream in(std::string(SHEARCELL_TEST_SCENES) + "/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str());
}

/// Shear long enough (tens of seconds) to be cancelled, streamed or interrupted.
inline json long_scene() {
  json s = load_scene();
  s["protocol"][1]["strain"] = 3.0;
  s["output"]["observables_every"] = {{"strain", 0.01}};
  s["output"]["frames_every"] = {{"strain", 1.0}};
  s["output"]["checkpoint_every"] = {{"strain", 0.02}};
  return s;
}

inline std::string temp_dir(const std::string& tag) {
  std::random_device rd;
  auto dir = std::filesystem::temp_directory_path() /
             ("shearcell-" + tag + "-" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

class ServiceFixture : public ::testing::Test {
 protected:
  /// Tests adjust the config before start().
  ServerConfig config;
  std::unique_ptr<Service> service;
  std::string data_dir;

  void SetUp() override {
    data_dir = temp_dir("api");
    config.port = 0;
    config.data_dir = data_dir;
    config.workers = 1;
    config.http_threads = 12;
    config.max_streams = 4;
    config.heartbeat_s = 0.3;
    config.max_queue = 16;
    config.log_level = "warn";
  }
  void TearDown() override {
    if (service) service->stop();
    service.reset();
    std::error_code ec;
    std::filesystem::remove_all(data_dir, ec);
  }
  void start() {
    service = std::make_unique<Service>(config);
    std::string error;
    ASSERT_TRUE(service->start(error)) << error;
  }
  void restart() {
    service->stop();
    service.reset();
    config.port = 0;
    start();
  }
  std::unique_ptr<httplib::Client> client() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", service->port());
    c->set_read_timeout(30, 0);
    c->set_connection_timeout(5, 0);
    if (!config.token.empty()) c->set_bearer_token_auth(config.token.c_str());
    return c;
  }
  httplib::Result post_json(const std::string& path, const json& body,
                            const httplib::Headers& headers = {}) const {
    return client()->Post(path.c_str(), headers, body.dump(), "application/json");
  }
  json get_json(const std::string& path, int expect = 200) const {
    auto r = client()->Get(path.c_str());
    EXPECT_TRUE(r) << path;
    if (!r) return {};
    EXPECT_EQ(r->status, expect) << path << ": " << r->body;
    return json::parse(r->body, nullptr, false);
  }
  std::string submit(const json& scene) const {
    auto r = post_json("/v1/jobs", scene);
    EXPECT_TRUE(r);
    if (!r) return "";
    EXPECT_EQ(r->status, 201) << r->body;
    return json::parse(r->body).value("id", "");
  }
  /// Polls the job until it is in one of the states (or the timeout passes).
  json wait_for(const std::string& id, std::initializer_list<const char*> states,
                double timeout_s = 90) const {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    json job;
    while (std::chrono::steady_clock::now() < deadline) {
      auto r = client()->Get(("/v1/jobs/" + id).c_str());
      if (r && r->status == 200) {
        job = json::parse(r->body);
        for (const char* s : states)
          if (job["state"] == s) return job;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ADD_FAILURE() << "job " << id
                  << " did not reach the state; last: " << job.dump().substr(0, 400);
    return job;
  }
  /// Checks a problem+json answer: status, type slug, and returns the body.
  static json expect_problem(const httplib::Result& r, int status, const std::string& slug) {
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << r->body;
    json body = json::parse(r->body, nullptr, false);
    EXPECT_TRUE(body.is_object()) << r->body;
    if (!body.is_object()) return {};
    EXPECT_EQ(body.value("type", ""), "/v1/problems/" + slug) << r->body;
    EXPECT_EQ(body.value("status", 0), status);
    EXPECT_FALSE(body.value("title", "").empty());
    EXPECT_TRUE(body.contains("detail"));
    return body;
  }
  static bool has_pointer(const json& problem, const std::string& pointer) {
    if (!problem.contains("errors")) return false;
    for (const auto& e : problem["errors"])
      if (e.value("pointer", "") == pointer && !e.value("detail", "").empty()) return true;
    return false;
  }
};

}  // namespace shearcell::server::test

// Live views of a running job: the long-poll, NDJSON and SSE streams with heartbeats,
// the stream cap answering 503 before the HTTP pool is exhausted.
#include <atomic>

#include "service_fixture.h"

namespace shearcell::server::test {
namespace {

using Streams = ServiceFixture;

TEST_F(Streams, LongPollWaitsForRecords) {
  start();
  const std::string blocker = submit(long_scene());
  const std::string id = submit(load_scene());
  // Queued job: the long-poll waits its full time and answers empty.
  const auto t0 = std::chrono::steady_clock::now();
  json empty = get_json("/v1/jobs/" + id + "/observables?after=0&wait=1");
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(empty["items"].empty());
  EXPECT_EQ(empty["state"], "queued");
  EXPECT_FALSE(empty["done"].get<bool>());
  EXPECT_GE(waited, 0.9);
  // Running job: the long-poll returns as soon as a record exists.
  json got = get_json("/v1/jobs/" + blocker + "/observables?after=0&wait=20");
  EXPECT_FALSE(got["items"].empty());
  EXPECT_GT(got["next"].get<int>(), 0);
  client()->Post(("/v1/jobs/" + blocker + "/cancel").c_str());
  // Follow the other job to its end through the cursor: nothing skipped or repeated.
  std::int64_t cursor = 0;
  std::vector<std::int64_t> seqs;
  for (int i = 0; i < 200; ++i) {
    json page =
        get_json("/v1/jobs/" + id + "/observables?after=" + std::to_string(cursor) + "&wait=5");
    for (const auto& item : page["items"]) seqs.push_back(item["seq"]);
    cursor = page["next"];
    if (page["done"].get<bool>()) break;
  }
  ASSERT_FALSE(seqs.empty());
  for (std::size_t i = 1; i < seqs.size(); ++i) EXPECT_LT(seqs[i - 1], seqs[i]);
  const json all = get_json("/v1/jobs/" + id + "/observables?after=0");
  EXPECT_EQ(all["items"].size(), seqs.size());
}

TEST_F(Streams, NdjsonFollowsLiveUntilEnd) {
  start();
  const std::string id = submit(long_scene());
  std::string received;
  std::atomic<bool> saw_observables{false};
  std::thread canceller([&] {
    while (!saw_observables.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::this_thread::sleep_for(std::chrono::milliseconds(700));  // a while of live events
    client()->Post(("/v1/jobs/" + id + "/cancel").c_str());
  });
  auto c = client();
  auto r = c->Get(("/v1/jobs/" + id + "/events").c_str(), [&](const char* data, std::size_t n) {
    received.append(data, n);
    if (received.find("\"type\":\"observables\"") != std::string::npos) saw_observables = true;
    return true;
  });
  saw_observables = true;
  canceller.join();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/x-ndjson");
  EXPECT_NE(received.find("\"type\":\"progress\""), std::string::npos);
  EXPECT_NE(received.find("\"state\":\"cancelled\""), std::string::npos);
  EXPECT_NE(received.rfind("\"type\":\"end\""), std::string::npos);
  std::istringstream lines(received);
  std::string line;
  std::int64_t last = 0;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    const json e = json::parse(line);
    EXPECT_EQ(e["seq"].get<std::int64_t>(), last + 1);
    last = e["seq"];
  }
}

TEST_F(Streams, QuietStreamsSendHeartbeats) {
  start();
  // One worker: the second job stays queued, so its streams see one event and then only
  // heartbeats (every 0.3 s here). The blocker must outlast both follows by far on a quiet
  // machine (long_scene's strain 3 took ~3 s once the force pass got faster).
  json blocking = long_scene();
  blocking["protocol"][1]["strain"] = 30.0;
  const std::string blocker = submit(blocking);
  const std::string id = submit(load_scene());
  const auto follow = [&](const httplib::Headers& headers) {
    std::string received;
    const auto t0 = std::chrono::steady_clock::now();
    client()->Get(("/v1/jobs/" + id + "/events").c_str(), headers,
                  [&](const char* data, std::size_t n) {
                    received.append(data, n);
                    return std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(1200);
                  });
    return received;
  };
  const std::string sse = follow({{"Accept", "text/event-stream"}});
  EXPECT_EQ(sse.rfind("retry: 2000\n\nid: 1\nevent: state\ndata: {", 0), 0u) << sse;
  EXPECT_NE(sse.find("\n\n: heartbeat\n\n"), std::string::npos) << sse;
  const std::string ndjson = follow({});
  EXPECT_EQ(ndjson.rfind("{\"data\":{\"state\":\"queued\"}", 0), 0u) << ndjson;
  EXPECT_NE(ndjson.find("}\n\n"), std::string::npos) << "an empty line is a heartbeat";
  EXPECT_EQ(get_json("/v1/jobs/" + id)["state"], "queued");
  client()->Post(("/v1/jobs/" + id + "/cancel").c_str());
  client()->Post(("/v1/jobs/" + blocker + "/cancel").c_str());
  wait_for(blocker, {"cancelled"});
}

TEST_F(Streams, CapAnswers503AndFreesSlots) {
  config.max_streams = 2;
  config.http_threads = 6;
  start();
  const std::string id = submit(long_scene());
  wait_for(id, {"running"});
  std::atomic<int> open{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> holders;
  for (int i = 0; i < 2; ++i) {
    holders.emplace_back([&] {
      auto c = client();
      bool counted = false;
      c->Get(("/v1/jobs/" + id + "/events").c_str(), [&](const char*, std::size_t) {
        if (!counted) {
          counted = true;
          ++open;
        }
        return !stop.load();
      });
    });
  }
  for (int i = 0; i < 100 && open.load() < 2; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(open.load(), 2);
  auto r = client()->Get(("/v1/jobs/" + id + "/events").c_str());
  const json p = expect_problem(r, 503, "too-many-streams");
  EXPECT_EQ(r->get_header_value("Retry-After"), "2");
  EXPECT_EQ(p["limit"]["name"], "max_streams");
  // Ordinary requests still get threads while the streams hold theirs.
  EXPECT_EQ(get_json("/v1/jobs/" + id)["state"], "running");
  auto metrics = client()->Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->body.find("shearcell_streams_active 2"), std::string::npos);
  stop = true;
  for (auto& t : holders) t.join();
  // The slots come back once the clients go (their next write fails, at most a heartbeat).
  bool reopened = false;
  for (int i = 0; i < 50 && !reopened; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    int status = 0;
    client()->Get(("/v1/jobs/" + id + "/events?after=100000").c_str(),
                  [&](const httplib::Response& resp) {
                    status = resp.status;
                    return true;
                  },
                  [&](const char*, std::size_t) { return false; });
    reopened = status == 200;
  }
  EXPECT_TRUE(reopened);
  client()->Post(("/v1/jobs/" + id + "/cancel").c_str());
  wait_for(id, {"cancelled"});
}

}  // namespace
}  // namespace shearcell::server::test

// POST /v1/sweeps with an Idempotency-Key (service.md), over HTTP against the in-process
// daemon: a retry with the same key and body gets the original sweep back (200) and
// creates no job, the same key with another body is refused (422), across a restart, and
// the same key sent several times at once makes one sweep.
#include <thread>
#include <vector>

#include "service_fixture.h"

namespace shearcell::server::test {
namespace {

using SweepIdempotency = ServiceFixture;

json sweep_body(const json& values) {
  return {{"scene", long_scene()},
          {"parameter", "/contact/rotation_threshold/mu_c"},
          {"values", values},
          {"tags", {{"study", "idempotency"}}}};
}

TEST_F(SweepIdempotency, SameKeyReplaysTheSweepOtherBodyIsRefusedAlsoAfterARestart) {
  start();
  const json body = sweep_body({0.2, 0.4});
  const httplib::Headers key{{"Idempotency-Key", "sweep-retry-1"}};
  auto first = post_json("/v1/sweeps", body, key);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 201) << first->body;
  const json sweep = json::parse(first->body);
  const std::string id = sweep["id"];
  ASSERT_EQ(sweep["jobs"].size(), 2u);

  // The retry: the same sweep with the same jobs, no new job.
  auto again = post_json("/v1/sweeps", body, key);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200) << again->body;
  const json replayed = json::parse(again->body);
  EXPECT_EQ(replayed["id"], id);
  EXPECT_EQ(again->get_header_value("Location"), "/v1/sweeps/" + id);
  EXPECT_EQ(replayed["jobs"][0]["job_id"], sweep["jobs"][0]["job_id"]);
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 2u);

  // Another body under the key, and a malformed key: refused, nothing created.
  const json other = sweep_body({0.2, 0.6});
  const json reused =
      expect_problem(post_json("/v1/sweeps", other, key), 422, "idempotency-key-reused");
  EXPECT_NE(reused.value("detail", "").find(id), std::string::npos) << reused;
  expect_problem(post_json("/v1/sweeps", body, {{"Idempotency-Key", std::string(256, 'k')}}), 400,
                 "invalid-request");
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 2u);

  // Cancelled (so nothing runs across the restart), the key still names the sweep.
  auto c = client()->Post(("/v1/sweeps/" + id + "/cancel").c_str());
  ASSERT_TRUE(c);
  for (const auto& j : sweep["jobs"]) wait_for(j["job_id"], {"cancelled"});
  restart();
  auto after = post_json("/v1/sweeps", body, key);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200) << after->body;
  EXPECT_EQ(json::parse(after->body)["id"], id);
  expect_problem(post_json("/v1/sweeps", other, key), 422, "idempotency-key-reused");
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 2u);

  // A new key is a new sweep; no key, as before, always is.
  auto fresh = post_json("/v1/sweeps", body, {{"Idempotency-Key", "sweep-retry-2"}});
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->status, 201) << fresh->body;
  EXPECT_NE(json::parse(fresh->body)["id"], id);
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 4u);
}

TEST_F(SweepIdempotency, TheSameKeySentAtOnceMakesOneSweep) {
  start();
  const json body = sweep_body({0.3});
  constexpr std::size_t kClients = 6;
  std::vector<int> status(kClients, 0);
  std::vector<std::string> ids(kClients);
  // One request first: httplib's client keeps function-local static regexes, built by the
  // first client; built inside the threads, TSan cannot see the (uninstrumented) library's
  // init guard and reports the threads' reads as a race (tests/sanitizers/tsan.supp).
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 0u);
  std::vector<std::thread> clients;
  for (std::size_t i = 0; i < kClients; ++i) {
    clients.emplace_back([&, i] {
      auto r = post_json("/v1/sweeps", body, {{"Idempotency-Key", "at-once"}});
      if (!r) return;
      status[i] = r->status;
      ids[i] = json::parse(r->body, nullptr, false).value("id", "");
    });
  }
  for (auto& t : clients) t.join();
  int created = 0;
  for (std::size_t i = 0; i < kClients; ++i) {
    EXPECT_TRUE(status[i] == 201 || status[i] == 200) << status[i];
    created += status[i] == 201 ? 1 : 0;
    EXPECT_EQ(ids[i], ids[0]);
  }
  EXPECT_EQ(created, 1);
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 1u);
  auto c = client()->Post(("/v1/sweeps/" + ids[0] + "/cancel").c_str());
  ASSERT_TRUE(c);
}

}  // namespace
}  // namespace shearcell::server::test

// Every bad input of the contract answers its status with a problem+json body, and the
// daemon keeps serving afterwards.
#include "service_fixture.h"

namespace shearcell::server::test {
namespace {

class BadInput : public ServiceFixture {
 protected:
  void SetUp() override {
    ServiceFixture::SetUp();
    config.max_body_bytes = 64 * 1024;
    config.max_particles = 500;
    config.max_steps = 1'000'000;
  }
  httplib::Result post_raw(const std::string& path, const std::string& body,
                           const std::string& type) const {
    return client()->Post(path.c_str(), body, type.c_str());
  }
};

TEST_F(BadInput, MalformedJsonIs400) {
  start();
  const json p = expect_problem(post_raw("/v1/jobs", "{\"name\": ", "application/json"), 400,
                                "malformed-json");
  EXPECT_FALSE(p.value("detail", "").empty());
  expect_problem(post_raw("/v1/jobs", "", "application/json"), 400, "malformed-json");
  expect_problem(
      post_raw("/v1/jobs", std::string(200, '[') + std::string(200, ']'), "application/json"), 400,
      "malformed-json");
  expect_problem(post_raw("/v1/sweeps", "[1,", "application/json"), 400, "malformed-json");
}

TEST_F(BadInput, NonJsonBodyIs415AndFormJsonIsAccepted) {
  start();
  expect_problem(post_raw("/v1/jobs", "<scene/>", "application/xml"), 415,
                 "unsupported-media-type");
  expect_problem(post_raw("/v1/jobs", "name=x&seed=1", "application/x-www-form-urlencoded"), 415,
                 "unsupported-media-type");
  // curl -d @scene.json sends a form content type: read as JSON when it parses.
  std::string big = load_scene().dump(2);
  big += std::string(10000, ' ');  // beyond the library's 8 KiB form limit
  auto r = post_raw("/v1/jobs", big, "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 201) << r->body;
}

TEST_F(BadInput, OversizedBodyIs413WithLimit) {
  start();
  json scene = load_scene();
  scene["name"] = std::string(100 * 1024, 'x');
  const json p = expect_problem(post_json("/v1/jobs", scene), 413, "body-too-large");
  EXPECT_EQ(p["limit"]["name"], "max_body_bytes");
  EXPECT_EQ(p["limit"]["value"], 64 * 1024);
  EXPECT_EQ(get_json("/healthz")["status"], "ok");
}

TEST_F(BadInput, InvalidSceneListsEveryPointer) {
  start();
  json scene = load_scene();
  scene["particles"]["radius"]["min"] = -1.0;  // out of range
  scene["seed"] = "seven";                     // wrong type
  scene["particlez"] = json::object();         // unknown field
  const json p = expect_problem(post_json("/v1/jobs", scene), 422, "invalid-scene");
  EXPECT_TRUE(has_pointer(p, "/particles/radius/min")) << p.dump();
  EXPECT_TRUE(has_pointer(p, "/seed")) << p.dump();
  EXPECT_TRUE(has_pointer(p, "/particlez")) << p.dump();
  expect_problem(post_json("/v1/jobs", json::array({1, 2})), 422, "invalid-scene");
  // Wrapped: the pointers point into the request body.
  const json w =
      expect_problem(post_json("/v1/jobs", {{"scene", scene}, {"tags", {{"a", 1}}}, {"x", 1}}), 422,
                     "invalid-request");
  EXPECT_TRUE(has_pointer(w, "/tags/a")) << w.dump();
  EXPECT_TRUE(has_pointer(w, "/x")) << w.dump();
  const json ws = expect_problem(post_json("/v1/jobs", {{"scene", scene}}), 422, "invalid-scene");
  EXPECT_TRUE(has_pointer(ws, "/scene/particles/radius/min")) << ws.dump();
  json from_file = load_scene();
  from_file["particles"] = {{"from_file", "/etc/passwd"}};
  const json ff = expect_problem(post_json("/v1/jobs", from_file), 422, "invalid-scene");
  EXPECT_TRUE(has_pointer(ff, "/particles/from_file"));
}

TEST_F(BadInput, SweepTagsFollowTheJobTagRules) {
  start();
  // Every job of a sweep carries its tags, so they are checked as a job's are: a name
  // with ':' or '/' could never be listed with ?tag=KEY:VALUE.
  const json bad_tags = {{"a:b", "x"}, {"c/d", "x"}, {"ok", std::string(300, 'v')}};
  const json p = expect_problem(
      post_json(
          "/v1/sweeps",
          {{"scene", load_scene()}, {"parameter", "/seed"}, {"values", {1}}, {"tags", bad_tags}}),
      422, "invalid-request");
  EXPECT_TRUE(has_pointer(p, "/tags/a:b")) << p.dump();
  EXPECT_TRUE(has_pointer(p, "/tags/c~1d")) << p.dump();
  EXPECT_TRUE(has_pointer(p, "/tags/ok")) << p.dump();
  const json j = expect_problem(
      post_json("/v1/jobs", {{"scene", load_scene()}, {"tags", bad_tags}}), 422, "invalid-request");
  EXPECT_EQ(j["errors"], p["errors"]);
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 0u);
}

TEST_F(BadInput, LimitsAreNamed) {
  start();
  json scene = load_scene();
  scene["particles"]["count"] = 100000;
  const json p = expect_problem(post_json("/v1/jobs", scene), 422, "limit-exceeded");
  EXPECT_EQ(p["limit"]["name"], "max_particles");
  EXPECT_EQ(p["limit"]["value"], 500);
  EXPECT_TRUE(has_pointer(p, "/particles/count"));
  json steps = load_scene();
  steps["protocol"][1] = {{"stage", "shear"}, {"inertial_number", 0.01}, {"steps", 5'000'000}};
  const json s = expect_problem(post_json("/v1/jobs", steps), 422, "limit-exceeded");
  EXPECT_EQ(s["limit"]["name"], "max_steps");
}

TEST_F(BadInput, UnknownAndPathLikeIdsAre404) {
  start();
  for (const std::string id :
       {"doesnotexist0000", "j00000000000000000000", "..", "%2E%2E", "J01A2761BE52D6575165F"}) {
    expect_problem(client()->Get(("/v1/jobs/" + id).c_str()), 404, "job-not-found");
    expect_problem(client()->Post(("/v1/jobs/" + id + "/cancel").c_str()), 404, "job-not-found");
    expect_problem(client()->Delete(("/v1/jobs/" + id).c_str()), 404, "job-not-found");
    for (const char* sub : {"/observables", "/events", "/log", "/trajectory", "/analysis"})
      expect_problem(client()->Get(("/v1/jobs/" + id + sub).c_str()), 404, "job-not-found");
  }
  // Encoded slashes never reach a handler as an id.
  for (const char* path : {"/v1/jobs/..%2F..%2Fetc%2Fpasswd", "/v1/jobs/j0..%2F../log"}) {
    auto r = client()->Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404);
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  }
}

TEST_F(BadInput, BadQueryParametersAre400) {
  start();
  const std::string id = submit(load_scene());
  expect_problem(client()->Get("/v1/jobs?state=done"), 400, "invalid-parameter");
  expect_problem(client()->Get("/v1/jobs?limit=0"), 400, "invalid-parameter");
  expect_problem(client()->Get("/v1/jobs?limit=abc"), 400, "invalid-parameter");
  expect_problem(client()->Get("/v1/jobs?tag=novalue"), 400, "invalid-parameter");
  expect_problem(client()->Get("/v1/jobs?page_token=..%2F"), 400, "invalid-parameter");
  const std::string base = "/v1/jobs/" + id;
  expect_problem(client()->Get((base + "/observables?after=-1").c_str()), 400, "invalid-parameter");
  expect_problem(client()->Get((base + "/observables?wait=9999").c_str()), 400,
                 "invalid-parameter");
  expect_problem(client()->Get((base + "/observables?limit=x").c_str()), 400, "invalid-parameter");
  expect_problem(client()->Get((base + "/events?after=x").c_str()), 400, "invalid-parameter");
  expect_problem(
      client()->Get((base + "/events").c_str(), httplib::Headers{{"Last-Event-ID", "abc"}}), 400,
      "invalid-parameter");
  wait_for(id, {"succeeded"});
}

TEST_F(BadInput, QueueFullIs503WithRetryAfter) {
  config.max_queue = 1;
  start();
  const std::string running = submit(long_scene());
  wait_for(running, {"running"});
  const std::string queued = submit(long_scene());
  auto r = post_json("/v1/jobs", long_scene());
  const json p = expect_problem(r, 503, "queue-full");
  EXPECT_EQ(r->get_header_value("Retry-After"), "5");
  EXPECT_EQ(p["limit"]["name"], "max_queue");
  // A sweep that needs more slots than are free is refused whole.
  expect_problem(post_json("/v1/sweeps",
                           {{"scene", load_scene()}, {"parameter", "/seed"}, {"values", {1, 2}}}),
                 503, "queue-full");
  for (const auto& id : {queued, running}) client()->Post(("/v1/jobs/" + id + "/cancel").c_str());
  wait_for(running, {"cancelled"});
}

TEST_F(BadInput, BearerTokenGuardsAllButHealthz) {
  config.token = "s3cret";
  start();
  httplib::Client anon("127.0.0.1", service->port());
  auto h = anon.Get("/healthz");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  auto r = anon.Get("/v1/jobs");
  const json p = expect_problem(r, 401, "unauthorized");
  EXPECT_NE(r->get_header_value("WWW-Authenticate").find("Bearer"), std::string::npos);
  expect_problem(anon.Get("/metrics"), 401, "unauthorized");
  expect_problem(anon.Post("/v1/jobs", load_scene().dump(), "application/json"), 401,
                 "unauthorized");
  httplib::Client wrong("127.0.0.1", service->port());
  wrong.set_bearer_token_auth("nope");
  expect_problem(wrong.Get("/v1/service-info"), 401, "unauthorized");
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 0u);  // the fixture's client has the token
}

}  // namespace
}  // namespace shearcell::server::test

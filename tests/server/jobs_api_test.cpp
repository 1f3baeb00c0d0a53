// Routes of service.md answering with their contract: the job lifecycle, listing and
// paging, idempotency, cancel and delete, sweeps, from_job, the service endpoints.
#include <iterator>

#include "service_fixture.h"
#include "shearcell/server/worker_priority.h"

namespace shearcell::server::test {
namespace {

using JobsApi = ServiceFixture;

TEST_F(JobsApi, ServiceEndpointsAnswer) {
  start();
  EXPECT_EQ(get_json("/healthz").value("status", ""), "ok");
  EXPECT_EQ(get_json("/readyz").value("status", ""), "ready");
  const json info = get_json("/v1/service-info");
  EXPECT_EQ(info["workers"], 1);
  EXPECT_EQ(info["limits"]["max_queue"], 16);
  EXPECT_EQ(info["limits"]["max_streams"], 4);
  EXPECT_TRUE(info["versions"].contains("cpp_httplib"));
  auto m = client()->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->status, 200);
  EXPECT_NE(m->get_header_value("Content-Type").find("text/plain"), std::string::npos);
  EXPECT_NE(m->body.find("shearcell_queue_length 0"), std::string::npos);
  EXPECT_NE(m->body.find("shearcell_http_requests_total"), std::string::npos);
  expect_problem(client()->Get("/no/such/route"), 404, "not-found");
  // A known path with a method it does not take.
  auto put = client()->Put("/v1/jobs", "{}", "application/json");
  expect_problem(put, 405, "method-not-allowed");
  EXPECT_EQ(put->get_header_value("Allow"), "GET, POST");
  expect_problem(client()->Delete("/v1/jobs"), 405, "method-not-allowed");
  expect_problem(client()->Get("/v1/jobs/j00000000000000000000/cancel"), 405, "method-not-allowed");
  expect_problem(client()->Post("/v1/jobs/j00000000000000000000/log"), 405, "method-not-allowed");
  httplib::Request options;
  options.method = "OPTIONS";
  options.path = "/v1/jobs";
  auto o = client()->send(options);
  expect_problem(o, 405, "method-not-allowed");
  EXPECT_EQ(o->get_header_value("Allow"), "GET, POST");
  // A method the library does not know: 400, and the body says which.
  httplib::Request foo;
  foo.method = "FOO";
  foo.path = "/v1/jobs";
  const json f = expect_problem(client()->send(foo), 400, "bad-request");
  EXPECT_NE(f.value("detail", "").find("'FOO' is not an HTTP method"), std::string::npos) << f;
  EXPECT_EQ(get_json("/healthz").value("status", ""), "ok");
}

TEST_F(JobsApi, JobRunsToSuccessWithEveryView) {
  start();
  auto r = post_json("/v1/jobs", load_scene());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const json created = json::parse(r->body);
  const std::string id = created["id"];
  EXPECT_EQ(r->get_header_value("Location"), "/v1/jobs/" + id);
  // A free worker may already have taken it by the time the answer is written.
  EXPECT_TRUE(created["state"] == "queued" || created["state"] == "running") << created["state"];
  EXPECT_EQ(created["scene"]["name"], "server-test");

  const json job = wait_for(id, {"succeeded", "failed"});
  ASSERT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_EQ(job["progress"]["fraction"], 1.0);
  for (const char* k : {"stage", "step", "total_steps", "strain", "target_strain", "sim_time",
                        "wall_elapsed_s", "steps_per_second", "eta_s"})
    EXPECT_TRUE(job["progress"].contains(k)) << k;
  EXPECT_TRUE(job["timings"]["run_s"].is_number());
  EXPECT_TRUE(job["summary"].is_object());
  EXPECT_TRUE(job["error"].is_null());
  // Every job reports its run diagnostics (docs/diagnostics.md) and its warnings.
  const json& diagnostics = job["summary"]["diagnostics"];
  EXPECT_GT(diagnostics["steps_per_period"].get<double>(), 10) << diagnostics;
  EXPECT_GT(diagnostics["energy_balance"]["steps"].get<std::int64_t>(), 0) << diagnostics;
  EXPECT_GT(diagnostics["max_overlap"].get<double>(), 0) << diagnostics;
  EXPECT_TRUE(job["summary"]["warnings"].is_array());

  const std::string base = "/v1/jobs/" + id;
  const json page = get_json(base + "/observables?after=0&limit=3");
  EXPECT_EQ(page["items"].size(), 3u);
  EXPECT_EQ(page["state"], "succeeded");
  EXPECT_FALSE(page["done"].get<bool>());
  for (const auto& item : page["items"]) {
    EXPECT_EQ(item["type"], "observables");
    for (const char* k : {"step", "time", "strain", "stage", "kind", "stress", "mu_star"})
      EXPECT_TRUE(item["data"].contains(k)) << k;
  }
  const json rest =
      get_json(base + "/observables?after=" + std::to_string(page["next"].get<int>()));
  EXPECT_TRUE(rest["done"].get<bool>());
  EXPECT_GT(rest["items"].size(), 0u);
  EXPECT_GT(rest["items"][0]["seq"].get<int>(), page["items"][2]["seq"].get<int>());

  auto log = client()->Get((base + "/log").c_str());
  ASSERT_TRUE(log);
  EXPECT_EQ(log->status, 200);
  EXPECT_NE(log->body.find("state succeeded"), std::string::npos);
  EXPECT_NE(log->body.find("shortest mode"), std::string::npos) << log->body;

  auto traj = client()->Get((base + "/trajectory").c_str());
  ASSERT_TRUE(traj);
  EXPECT_EQ(traj->status, 200);
  EXPECT_EQ(traj->get_header_value("Content-Type"), "application/x-hdf5");
  EXPECT_EQ(traj->get_header_value("Content-Length"), std::to_string(traj->body.size()));
  ASSERT_GT(traj->body.size(), 8u);
  EXPECT_EQ(traj->body.substr(1, 3), "HDF");

  const json analysis = get_json(base + "/analysis");
  EXPECT_TRUE(analysis.contains("critical_state"));
  EXPECT_FALSE(analysis["partial"].get<bool>());

  // NDJSON: a finished job's stream is its whole history, ending with the end event.
  auto events = client()->Get((base + "/events").c_str());
  ASSERT_TRUE(events);
  EXPECT_EQ(events->status, 200);
  EXPECT_EQ(events->get_header_value("Content-Type"), "application/x-ndjson");
  std::istringstream lines(events->body);
  std::string line;
  std::int64_t expected = 1;
  std::string last_type;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    const json e = json::parse(line);
    EXPECT_EQ(e["seq"].get<std::int64_t>(), expected++);
    last_type = e["type"];
  }
  EXPECT_EQ(last_type, "end");
  EXPECT_EQ(expected - 1, job["last_seq"].get<std::int64_t>());
  // The only job: every one of its events is counted, the end event too.
  auto m = client()->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_NE(m->body.find("\nshearcell_events_total " + std::to_string(expected - 1) + "\n"),
            std::string::npos)
      << m->body;
}

TEST_F(JobsApi, SseResumesAfterLastEventId) {
  start();
  const std::string id = submit(load_scene());
  wait_for(id, {"succeeded"});
  httplib::Headers h{{"Accept", "text/event-stream"}, {"Last-Event-ID", "5"}};
  auto r = client()->Get(("/v1/jobs/" + id + "/events").c_str(), h);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/event-stream");
  EXPECT_EQ(r->body.find("id: 5\n"), std::string::npos);
  EXPECT_NE(r->body.find("id: 6\n"), std::string::npos);
  EXPECT_NE(r->body.find("event: end\n"), std::string::npos);
  // ?after= gives the same window.
  auto q = client()->Get(("/v1/jobs/" + id + "/events?after=5").c_str(),
                         httplib::Headers{{"Accept", "text/event-stream"}});
  ASSERT_TRUE(q);
  EXPECT_EQ(q->body, r->body);
}

TEST_F(JobsApi, ListFiltersPagesNewestFirst) {
  config.workers = 1;
  start();
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    json body = {{"scene", load_scene()},
                 {"tags", {{"batch", i < 2 ? "a" : "b"}, {"n", std::to_string(i)}}}};
    auto r = post_json("/v1/jobs", body);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
    ids.push_back(json::parse(r->body)["id"]);
  }
  json all = get_json("/v1/jobs");
  ASSERT_EQ(all["jobs"].size(), 3u);
  EXPECT_EQ(all["jobs"][0]["id"], ids[2]);
  EXPECT_EQ(all["jobs"][2]["id"], ids[0]);
  EXPECT_TRUE(all["next_page_token"].is_null());

  json p1 = get_json("/v1/jobs?limit=2");
  ASSERT_EQ(p1["jobs"].size(), 2u);
  ASSERT_TRUE(p1["next_page_token"].is_string());
  json p2 = get_json("/v1/jobs?limit=2&page_token=" + p1["next_page_token"].get<std::string>());
  ASSERT_EQ(p2["jobs"].size(), 1u);
  EXPECT_EQ(p2["jobs"][0]["id"], ids[0]);
  EXPECT_TRUE(p2["next_page_token"].is_null());

  json a = get_json("/v1/jobs?tag=batch:a");
  EXPECT_EQ(a["jobs"].size(), 2u);
  json b = get_json("/v1/jobs?tag=batch:a&tag=n:1");
  ASSERT_EQ(b["jobs"].size(), 1u);
  EXPECT_EQ(b["jobs"][0]["id"], ids[1]);
  EXPECT_EQ(b["jobs"][0]["tags"]["n"], "1");

  for (const auto& id : ids) wait_for(id, {"succeeded"});
  EXPECT_EQ(get_json("/v1/jobs?state=succeeded")["jobs"].size(), 3u);
  EXPECT_EQ(get_json("/v1/jobs?state=queued")["jobs"].size(), 0u);
}

TEST_F(JobsApi, IdempotencyKeyReplaysOrConflicts) {
  start();
  const json scene = load_scene();
  httplib::Headers key{{"Idempotency-Key", "k-123"}};
  auto first = post_json("/v1/jobs", scene, key);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 201);
  auto again = post_json("/v1/jobs", scene, key);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(json::parse(again->body)["id"], json::parse(first->body)["id"]);
  json other = scene;
  other["seed"] = 99;
  expect_problem(post_json("/v1/jobs", other, key), 422, "idempotency-key-reused");
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 1u);
}

TEST_F(JobsApi, CancelAndDeleteFollowTheStateMachine) {
  start();
  const std::string running = submit(long_scene());
  const std::string queued = submit(long_scene());
  wait_for(running, {"running"});
  // Delete while not finished: 409.
  expect_problem(client()->Delete(("/v1/jobs/" + running).c_str()), 409, "job-running");
  // A queued job is cancelled at once.
  auto c1 = client()->Post(("/v1/jobs/" + queued + "/cancel").c_str());
  ASSERT_TRUE(c1);
  EXPECT_EQ(c1->status, 202);
  EXPECT_EQ(json::parse(c1->body)["state"], "cancelled");
  auto c2 = client()->Post(("/v1/jobs/" + queued + "/cancel").c_str());
  ASSERT_TRUE(c2);
  EXPECT_EQ(c2->status, 200) << "cancel is idempotent";
  // A running job winds down through cancelling.
  auto c3 = client()->Post(("/v1/jobs/" + running + "/cancel").c_str());
  ASSERT_TRUE(c3);
  EXPECT_EQ(c3->status, 202);
  const json done = wait_for(running, {"cancelled"});
  EXPECT_EQ(done["state"], "cancelled");
  // The state events show the path.
  auto ev = client()->Get(("/v1/jobs/" + running + "/events").c_str());
  ASSERT_TRUE(ev);
  EXPECT_NE(ev->body.find("\"state\":\"cancelling\""), std::string::npos);
  EXPECT_NE(ev->body.find("\"state\":\"cancelled\""), std::string::npos);
  // Delete a finished job: 204, then it is gone with its files.
  auto d = client()->Delete(("/v1/jobs/" + running).c_str());
  ASSERT_TRUE(d);
  EXPECT_EQ(d->status, 204);
  EXPECT_FALSE(std::filesystem::exists(data_dir + "/jobs/" + running));
  expect_problem(client()->Get(("/v1/jobs/" + running).c_str()), 404, "job-not-found");
}

namespace {
struct ThreadPriority {
  std::string name;
  int nice = 0;
};
/// Name and nice value of every thread of this process, from /proc.
std::vector<ThreadPriority> thread_priorities() {
  std::vector<ThreadPriority> out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream stat(task.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const auto open = text.find('('), close = text.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;  // thread ended
    std::istringstream rest(text.substr(close + 2));
    std::vector<std::string> fields{std::istream_iterator<std::string>(rest), {}};
    if (fields.size() < 17) continue;
    out.push_back({text.substr(open + 1, close - open - 1), std::stoi(fields[16])});  // field 19
  }
  return out;
}
}  // namespace

TEST_F(JobsApi, SimulationThreadsRunBelowTheHttpThreads) {
  config.worker_nice = 7;
  config.threads_per_job = 2;
  start();
  const std::string id = submit(long_scene());
  wait_for(id, {"running"});
  // The listing must see the engine team too: wait for its threads to be up.
  const int base = this_thread_nice();  // the daemon's own level
  std::vector<ThreadPriority> workers;
  for (int i = 0; i < 200 && workers.size() < 2; ++i) {
    workers.clear();
    for (const auto& t : thread_priorities())
      if (t.name == "sc-worker") workers.push_back(t);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(workers.size(), 2u) << "the worker and its engine thread";
  for (const auto& w : workers) EXPECT_EQ(w.nice, std::min(19, base + 7));
  int http_like = 0;  // every other thread keeps the daemon's priority
  for (const auto& t : thread_priorities())
    if (t.name != "sc-worker") {
      EXPECT_EQ(t.nice, base) << t.name;
      ++http_like;
    }
  EXPECT_GT(http_like, config.http_threads);
  const json info = json::parse(client()->Get("/v1/service-info")->body);
  EXPECT_EQ(info["worker_nice"], 7);
  client()->Post(("/v1/jobs/" + id + "/cancel").c_str());
  wait_for(id, {"cancelled"});
}

TEST_F(JobsApi, FinishedJobCannotBeCancelledAndRunningHasNoTrajectory) {
  start();
  const std::string id = submit(load_scene());
  const std::string longer = submit(long_scene());
  wait_for(id, {"succeeded"});
  expect_problem(client()->Post(("/v1/jobs/" + id + "/cancel").c_str()), 409, "job-finished");
  wait_for(longer, {"running"});
  expect_problem(client()->Get(("/v1/jobs/" + longer + "/trajectory").c_str()), 409,
                 "job-not-finished");
  client()->Post(("/v1/jobs/" + longer + "/cancel").c_str());
  wait_for(longer, {"cancelled"});
}

TEST_F(JobsApi, AnalysisIsConflictBeforeShear) {
  start();
  const std::string blocker = submit(long_scene());
  const std::string waiting = submit(load_scene());
  expect_problem(client()->Get(("/v1/jobs/" + waiting + "/analysis").c_str()), 409,
                 "analysis-unavailable");
  client()->Post(("/v1/jobs/" + blocker + "/cancel").c_str());
  client()->Post(("/v1/jobs/" + waiting + "/cancel").c_str());
  wait_for(blocker, {"cancelled"});
}

TEST_F(JobsApi, FromJobStartsFromTheFinalCheckpointOrAFrame) {
  start();
  const std::string blocker = submit(long_scene());  // keeps prep queued (one worker)
  const std::string prep = submit(load_scene());
  json next = load_scene();
  next["particles"] = {{"from_job", prep}};
  next["protocol"] =
      json::array({{{"stage", "shear"}, {"inertial_number", 0.01}, {"strain", 0.02}}});
  // Unfinished source: 422 at the pointer.
  const json early = expect_problem(post_json("/v1/jobs", next), 422, "invalid-scene");
  EXPECT_TRUE(has_pointer(early, "/particles/from_job")) << early.dump();
  client()->Post(("/v1/jobs/" + blocker + "/cancel").c_str());
  wait_for(prep, {"succeeded"});
  const std::string id = submit(next);
  const json job = wait_for(id, {"succeeded", "failed"});
  EXPECT_EQ(job["state"], "succeeded") << job["error"].dump();
  // With a frame, that frame of the job's trajectory (the CLI's from_file + frame): the
  // new run's first frame holds its discs, not the final state's.
  json framed = next;
  framed["particles"]["frame"] = 1;
  const std::string from_frame = submit(framed);
  const json framed_job = wait_for(from_frame, {"succeeded", "failed"});
  EXPECT_EQ(framed_job["state"], "succeeded") << framed_job["error"].dump();
  const json source_frame = get_json("/v1/jobs/" + prep + "/frames/1");
  EXPECT_EQ(get_json("/v1/jobs/" + from_frame + "/frames/0")["position"], source_frame["position"]);
  EXPECT_NE(get_json("/v1/jobs/" + id + "/frames/0")["position"], source_frame["position"]);
  json unknown = next;
  unknown["particles"]["from_job"] = "j00000000000000000000";
  const json p = expect_problem(post_json("/v1/jobs", unknown), 422, "invalid-scene");
  EXPECT_TRUE(has_pointer(p, "/particles/from_job"));
}

TEST_F(JobsApi, SweepRunsOneJobPerValueAndSeedAndFits) {
  start();
  json scene = load_scene();
  scene["protocol"][1]["strain"] = 0.12;
  json body = {{"scene", scene},
               {"parameter", "/contact/rotation_threshold/mu_c"},
               {"values", {0.1, 0.5, 1.0}},
               {"fit", "saturating_exponential"}};
  auto r = post_json("/v1/sweeps", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const json sweep = json::parse(r->body);
  const std::string id = sweep["id"];
  ASSERT_EQ(sweep["jobs"].size(), 3u);
  EXPECT_EQ(r->get_header_value("Location"), "/v1/sweeps/" + id);
  for (const auto& j : sweep["jobs"]) wait_for(j["job_id"], {"succeeded", "failed"});
  const json done = get_json("/v1/sweeps/" + id);
  EXPECT_EQ(done["state"], "succeeded");
  ASSERT_EQ(done["table"].size(), 3u);
  EXPECT_EQ(done["table"][0]["value"], 0.1);
  EXPECT_EQ(done["fit"]["model"], "saturating_exponential");
  // Jobs of the sweep are tagged with it.
  EXPECT_EQ(get_json("/v1/jobs?tag=sweep:" + id)["jobs"].size(), 3u);
  auto c = client()->Post(("/v1/sweeps/" + id + "/cancel").c_str());
  ASSERT_TRUE(c);
  EXPECT_EQ(c->status, 200) << "nothing left to cancel";
  expect_problem(client()->Get("/v1/sweeps/s00000000000000000000"), 404, "sweep-not-found");
  expect_problem(client()->Get("/v1/sweeps/%2E%2E"), 404, "sweep-not-found");
}

TEST_F(JobsApi, SweepUntilTheCriticalStateKeepsEveryRow) {
  // A real sweep whose shear ends at the critical state, over the strain cap: capped at
  // 0.2 the run is too short for the detector's 0.3-strain window, so that row has no
  // quantities but the job's id and reason; with caps 0.45 and 0.5 the detector ends the
  // stage before the cap (this small, fast scene is steady from strain ~0.01). Fewer than
  // 4 values with a critical state: the fit is not converged and has no parameters.
  start();
  json scene = load_scene();
  scene["protocol"][1]["until"] = {{"critical_state", true}};
  scene["output"].erase("checkpoint_every");
  scene["output"]["frames_every"] = {{"strain", 0.2}};
  json body = {{"scene", scene},
               {"parameter", "/protocol/1/strain"},
               {"values", {0.2, 0.45, 0.5}},
               {"fit", "saturating_exponential"}};
  auto r = post_json("/v1/sweeps", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const json sweep = json::parse(r->body);
  EXPECT_TRUE(sweep["partial"].get<bool>()) << "nothing has run yet";
  for (const auto& j : sweep["jobs"]) wait_for(j["job_id"], {"succeeded", "failed"});
  const json done = get_json("/v1/sweeps/" + sweep["id"].get<std::string>());
  EXPECT_EQ(done["state"], "succeeded");
  EXPECT_TRUE(done["partial"].get<bool>());
  ASSERT_EQ(done["table"].size(), 3u);
  auto analysis_of = [&](std::size_t k) {
    return get_json("/v1/jobs/" + done["jobs"][k]["job_id"].get<std::string>() + "/analysis");
  };

  const json& capped = done["table"][0];
  const json capped_state = analysis_of(0)["critical_state"];
  EXPECT_EQ(capped["value"], 0.2);
  EXPECT_FALSE(capped["complete"].get<bool>());
  EXPECT_TRUE(capped["quantities"].empty());
  ASSERT_EQ(capped["missing"].size(), 1u);
  EXPECT_EQ(capped["missing"][0]["job_id"], done["jobs"][0]["job_id"]);
  EXPECT_EQ(capped["missing"][0]["state"], "succeeded");
  EXPECT_EQ(capped["reason"], capped_state["reason"]);
  EXPECT_EQ(capped_state["until"]["ended_by"], "strain_cap");
  EXPECT_EQ(capped_state["reason"].get<std::string>().rfind(
                "the strain cap 0.2 was sheared without a critical state; sheared strain 0.2 is "
                "too short",
                0),
            0u)
      << capped_state["reason"];

  for (std::size_t k : {1u, 2u}) {
    const json& row = done["table"][k];
    const json state = analysis_of(k)["critical_state"];
    EXPECT_EQ(state["until"]["ended_by"], "critical_state") << state.dump();
    EXPECT_LT(state["sheared_strain"].get<double>(), body["values"][k].get<double>());
    EXPECT_GE(state["strain_end"].get<double>() - state["strain_begin"].get<double>(), 0.3);
    ASSERT_EQ(state["tests"].size(), 3u);
    EXPECT_TRUE(row["complete"].get<bool>());
    EXPECT_TRUE(row["quantities"].contains("mu_star"));
    EXPECT_TRUE(row["missing"].empty());
  }
  EXPECT_FALSE(done["fit"]["converged"].get<bool>());
  EXPECT_FALSE(done["fit"].contains("parameters"));
  EXPECT_NE(done["fit"]["message"].get<std::string>().find("at least 4 values"), std::string::npos);
}

TEST_F(JobsApi, SweepWithSeedsCancels) {
  start();
  json body = {{"scene", long_scene()},
               {"parameter", "/contact/rotation_threshold/mu_c"},
               {"values", {0.2, 0.4}},
               {"seeds", {1, 2}}};
  auto r = post_json("/v1/sweeps", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const json sweep = json::parse(r->body);
  ASSERT_EQ(sweep["jobs"].size(), 4u);
  EXPECT_EQ(sweep["jobs"][1]["seed"], 2);
  auto c = client()->Post(("/v1/sweeps/" + sweep["id"].get<std::string>() + "/cancel").c_str());
  ASSERT_TRUE(c);
  EXPECT_EQ(c->status, 202);
  for (const auto& j : sweep["jobs"]) wait_for(j["job_id"], {"cancelled"});
  EXPECT_EQ(get_json("/v1/sweeps/" + sweep["id"].get<std::string>())["state"], "cancelled");
  const json bad = expect_problem(post_json("/v1/sweeps", {{"scene", load_scene()}, {"values", 3}}),
                                  422, "invalid-request");
  EXPECT_TRUE(has_pointer(bad, "/parameter"));
  EXPECT_TRUE(has_pointer(bad, "/values"));
}

}  // namespace
}  // namespace shearcell::server::test

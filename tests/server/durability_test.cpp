// The store across restarts: a graceful stop (SIGTERM path) interrupts running jobs with
// a checkpoint and they resume, without logging recomputed observables twice, and with
// the analysis of the uninterrupted run; queued jobs queue again; cancelling becomes
// cancelled; finished jobs stay.
#include <algorithm>

#include "service_fixture.h"
#include "shearcell/io/checkpoint_file.h"

namespace shearcell::server::test {
namespace {

using Durability = ServiceFixture;

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str(), nullptr, false);
}

TEST_F(Durability, StopInterruptsAndRestartResumes) {
  start();
  const std::string done = submit(load_scene());
  wait_for(done, {"succeeded"});
  json scene = long_scene();
  scene["protocol"][1]["strain"] = 1.5;
  const std::string running = submit(scene);
  const std::string queued = submit(load_scene());
  // Let it shear past a few checkpoints.
  for (int i = 0; i < 300; ++i) {
    const json j = get_json("/v1/jobs/" + running);
    if (j["progress"].is_object() && j["progress"].value("strain", 0.0) > 0.06) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const auto t0 = std::chrono::steady_clock::now();
  service->stop();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  // Not the user's cancel: still running on disk, with a checkpoint to resume from.
  const json status = read_json_file(data_dir + "/jobs/" + running + "/status.json");
  EXPECT_EQ(status["state"], "running");
  EXPECT_TRUE(status["interrupted"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(data_dir + "/jobs/" + running + "/checkpoint.h5"));
  EXPECT_EQ(read_json_file(data_dir + "/jobs/" + queued + "/status.json")["state"], "queued");

  restart();
  EXPECT_EQ(get_json("/v1/jobs/" + done)["state"], "succeeded");
  const json resumed = wait_for(running, {"succeeded", "failed"}, 120);
  EXPECT_EQ(resumed["state"], "succeeded") << resumed["error"].dump();
  EXPECT_EQ(resumed["resumes"], 1);
  EXPECT_EQ(wait_for(queued, {"succeeded", "failed"})["state"], "succeeded");

  // The log says so, and observables are neither duplicated nor missing.
  auto events = client()->Get(("/v1/jobs/" + running + "/events").c_str());
  ASSERT_TRUE(events);
  EXPECT_NE(events->body.find("\"resumed\":true"), std::string::npos);
  EXPECT_NE(events->body.find("resumed from checkpoint"), std::string::npos);
  std::istringstream lines(events->body);
  std::string line;
  std::vector<std::int64_t> steps;
  std::int64_t seq = 0, ends = 0;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    const json e = json::parse(line);
    EXPECT_EQ(e["seq"].get<std::int64_t>(), ++seq);
    if (e["type"] == "observables") steps.push_back(e["data"]["step"]);
    if (e["type"] == "end") ++ends;
  }
  EXPECT_EQ(ends, 1);
  // The same records as an uninterrupted run of the same scene: none repeated, none lost.
  const std::string reference = submit(scene);
  wait_for(reference, {"succeeded"}, 120);
  const json ref = get_json("/v1/jobs/" + reference + "/observables?after=0&limit=10000");
  std::vector<std::int64_t> ref_steps;
  for (const auto& item : ref["items"]) ref_steps.push_back(item["data"]["step"]);
  EXPECT_EQ(steps, ref_steps);
}

TEST_F(Durability, ResumedJobHasTheAnalysisOfTheUninterruptedRun) {
  // Frames and force histograms all along the shear, and a critical state that starts
  // early: the analysis of the whole run covers what came before the interruption.
  json scene = load_scene();
  scene["protocol"][1]["strain"] = 3.0;
  scene["output"]["observables_every"] = {{"strain", 0.01}};
  scene["output"]["frames_every"] = {{"strain", 0.05}};
  scene["output"]["checkpoint_every"] = {{"strain", 0.02}};
  start();
  // The uninterrupted run first: where its critical-state window begins says where to stop.
  const std::string reference = submit(scene);
  ASSERT_EQ(wait_for(reference, {"succeeded", "failed"}, 120)["state"], "succeeded");
  json b = get_json("/v1/jobs/" + reference + "/analysis");
  ASSERT_TRUE(b.is_object() && b["critical_state"].is_object()) << b.dump().substr(0, 300);
  const double window_begin = b["critical_state"]["strain_begin"].get<double>();
  ASSERT_LT(window_begin, 2.8) << "the window must leave room to stop inside it";
  // Stop just inside the window, watching the records (one per 0.01 strain) rather than
  // the progress (every 0.5 s, coarser than the window on a quiet machine), and after a few
  // frames (one per 0.05 strain), which a window that opens at once would not leave.
  const double stop_at = std::max(window_begin + 0.05, 0.2);
  const std::string running = submit(scene);
  std::int64_t after = 0;
  for (bool reached = false; !reached;) {
    const json page =
        get_json("/v1/jobs/" + running + "/observables?after=" + std::to_string(after) +
                 "&limit=1000&wait=5");
    ASSERT_TRUE(page.is_object() && page.contains("items")) << page.dump().substr(0, 300);
    for (const auto& item : page["items"])
      if (item["data"].value("stage", "") == "shear" && item["data"].value("strain", 0.0) > stop_at)
        reached = true;
    after = page["next"].get<std::int64_t>();
    ASSERT_FALSE(page.value("done", false) && !reached) << "the job ended before the stop";
  }
  service->stop();
  const std::string checkpoint = data_dir + "/jobs/" + running + "/checkpoint.h5";
  ASSERT_EQ(read_json_file(data_dir + "/jobs/" + running + "/status.json")["state"], "running")
      << "the job ended before the stop";
  // Interrupted mid-shear: frames and force histograms on both sides of the checkpoint.
  const RunCursor at = io::read_checkpoint(checkpoint).cursor;
  const auto forces = io::read_checkpoint_contact_forces(checkpoint);
  EXPECT_TRUE(forces) << "the service's checkpoints carry the analysis's force histograms";
  std::int64_t steps_before = 0;
  if (forces)
    for (std::int64_t n : forces->items) steps_before += n;
  EXPECT_GT(steps_before, 0);
  EXPECT_GT(at.frames_written, 2);

  restart();
  const json resumed = wait_for(running, {"succeeded", "failed"}, 120);
  ASSERT_EQ(resumed["state"], "succeeded") << resumed["error"].dump();
  EXPECT_EQ(resumed["resumes"], 1);
  json a = get_json("/v1/jobs/" + running + "/analysis");
  ASSERT_TRUE(a.is_object());
  // The distributions and the profile cover the critical-state window, which the detector
  // ends at the last record; stopped inside the window, it holds both sides of the checkpoint.
  ASSERT_LT(window_begin, at.strain)
      << "the critical state starts after the interruption: nothing here tests the restore";
  EXPECT_GT(b["distributions"]["normal_force"]["records"].get<std::int64_t>(), 0);
  EXPECT_GT(b["velocity_profile"]["frames"].get<std::int64_t>(), 0);
  // Exactly equal (the engine is deterministic and the state restored bit for bit).
  EXPECT_EQ(a["distributions"], b["distributions"]);
  EXPECT_EQ(a["velocity_profile"], b["velocity_profile"]);
  a.erase("job_id");
  b.erase("job_id");
  EXPECT_EQ(a, b);
  // The job summary (GET /v1/jobs/{id}) holds the same analysis.
  const json ja = get_json("/v1/jobs/" + running), jb = get_json("/v1/jobs/" + reference);
  ASSERT_TRUE(ja.contains("summary") && jb.contains("summary")) << ja.dump().substr(0, 300);
  json sa = ja["summary"], sb = jb["summary"];
  // The run diagnostics of a resumed job cover what it ran after the resume (from_step).
  EXPECT_GT(sa["diagnostics"]["from_step"].get<std::int64_t>(), 0);
  EXPECT_EQ(sb["diagnostics"]["from_step"], 0);
  for (json* s : {&sa, &sb}) {
    s->erase("diagnostics");
    s->erase("warnings");
  }
  EXPECT_EQ(sa, sb);
}

TEST_F(Durability, CancellingBecomesCancelledAndFilesAreAtomic) {
  start();
  const std::string id = submit(long_scene());
  wait_for(id, {"running"});
  service->stop();
  // Simulate a crash between the cancel request and its end: status says cancelling.
  const std::string path = data_dir + "/jobs/" + id + "/status.json";
  json status = read_json_file(path);
  status["state"] = "cancelling";
  std::ofstream(path) << status.dump();
  // A torn last line in the event log (crash mid-append) is dropped on load.
  std::ofstream(data_dir + "/jobs/" + id + "/events.ndjson", std::ios::app) << "{\"seq\": 99, \"ty";
  restart();
  const json job = wait_for(id, {"cancelled"}, 10);
  EXPECT_EQ(job["state"], "cancelled");
  auto events = client()->Get(("/v1/jobs/" + id + "/events").c_str());
  ASSERT_TRUE(events);
  EXPECT_EQ(events->body.find("\"ty\n"), std::string::npos);
  EXPECT_NE(events->body.find("\"type\":\"end\""), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST_F(Durability, SecondDaemonOnTheSameDataDirOrPortIsRefused) {
  start();
  ServerConfig same_dir = config;
  same_dir.port = 0;
  Service second(same_dir);
  std::string error;
  EXPECT_FALSE(second.start(error));
  EXPECT_NE(error.find("in use"), std::string::npos) << error;
  ServerConfig same_port = config;
  same_port.port = service->port();
  same_port.data_dir = temp_dir("other");
  Service third(same_port);
  EXPECT_FALSE(third.start(error));
  EXPECT_NE(error.find("cannot bind"), std::string::npos) << error;
  std::filesystem::remove_all(same_port.data_dir);
}

TEST_F(Durability, MaxDiskFailsAJobBeforeItStarts) {
  config.max_disk = 1;  // any store is above one byte
  start();
  const std::string id = submit(load_scene());
  const json job = wait_for(id, {"failed"}, 20);
  EXPECT_EQ(job["error"]["kind"], "resource_limit");
  EXPECT_TRUE(job["timings"]["started_at"].is_null()) << "it never started";
}

TEST_F(Durability, RetainDaysExpiresFinishedJobs) {
  config.retain_days = 1.0 / 86400.0;  // one second
  start();
  const std::string id = submit(load_scene());
  wait_for(id, {"succeeded"});
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  restart();  // the janitor runs at start, then every minute
  for (int i = 0; i < 50 && std::filesystem::exists(data_dir + "/jobs/" + id); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(std::filesystem::exists(data_dir + "/jobs/" + id));
  expect_problem(client()->Get(("/v1/jobs/" + id).c_str()), 404, "job-not-found");
}

}  // namespace
}  // namespace shearcell::server::test

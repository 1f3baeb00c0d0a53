// Reliability under faults, load and hostile input (issue 14): descriptors and memory of
// stored jobs, submissions under a low descriptor limit, work limits refused at submit,
// limits enforced while a job runs, a full disk (a tmpfs mounted by the test), and the
// small hostile inputs (1e400, a stream cursor past the end, lower-case bearer, an open
// bind without a token, a sweep whose creation was cut short).
#include <arpa/inet.h>
#include <malloc.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cstring>
#include <set>

#include "loopback_client.h"
#include "service_fixture.h"
#include "shearcell/server/durable_file.h"

namespace shearcell::server::test {
namespace {

using Reliability = ServiceFixture;
namespace fs = std::filesystem;

/// Descriptors of this process that name a file under dir.
int open_files_under(const std::string& dir) {
  int n = 0;
  std::error_code ec;
  const std::string canonical = fs::canonical(dir, ec).string();
  for (const auto& entry : fs::directory_iterator("/proc/self/fd", ec)) {
    std::error_code e2;
    const std::string target = fs::read_symlink(entry.path(), e2).string();
    if (!e2 && target.rfind(canonical, 0) == 0) ++n;
  }
  return n;
}

/// A short job that logs many events: one observable record per 0.0005 of strain.
json chatty_scene() {
  json s = load_scene();
  s["output"]["observables_every"] = {{"strain", 0.0005}};
  return s;
}

std::size_t heap_in_use() {
  return mallinfo2().uordblks;
}

TEST_F(Reliability, FinishedJobsHoldNoFilesAndLittleMemory) {
  // A fresh daemon's own heap, on an empty store.
  start();
  service->stop();
  service.reset();
  malloc_trim(0);
  const std::size_t empty_before = heap_in_use();
  start();
  malloc_trim(0);
  const double daemon_heap = static_cast<double>(heap_in_use()) - static_cast<double>(empty_before);
  wait_for(submit(chatty_scene()), {"succeeded"});  // warms up the pools and HDF5
  malloc_trim(0);
  const std::size_t before = heap_in_use();
  constexpr int kJobs = 8;
  std::vector<std::string> ids;
  for (int i = 0; i < kJobs; ++i) {
    ids.push_back(submit(chatty_scene()));
    EXPECT_EQ(wait_for(ids.back(), {"succeeded", "failed"})["state"], "succeeded");
  }
  malloc_trim(0);
  const double growth = (static_cast<double>(heap_in_use()) - static_cast<double>(before)) / kJobs;
  EXPECT_EQ(open_files_under(data_dir + "/jobs"), 0);
  // What stored jobs cost: the same daemon started on them, against the empty one.
  service->stop();
  service.reset();
  malloc_trim(0);
  const std::size_t stopped = heap_in_use();
  start();
  malloc_trim(0);
  const double stored =
      (static_cast<double>(heap_in_use()) - static_cast<double>(stopped) - daemon_heap) /
      (kJobs + 1);
  std::printf(
      "[ figures  ] heap per stored finished job: %.0f bytes after a restart; heap growth per "
      "job run: %.0f bytes (%d jobs of %d events)\n",
      stored, growth, kJobs, get_json("/v1/jobs/" + ids.back())["last_seq"].get<int>());
  EXPECT_LT(stored, 20 * 1024.0);
  EXPECT_LT(growth, 64 * 1024.0);  // before: the whole event log and summary, ~1 MB
  EXPECT_EQ(open_files_under(data_dir + "/jobs"), 0);
  // Finished jobs still serve everything, from disk.
  const json job = get_json("/v1/jobs/" + ids.front());
  EXPECT_TRUE(job["scene"].is_object());
  EXPECT_EQ(job["scene"]["name"], "server-test");
  EXPECT_TRUE(job["summary"].is_object());
  EXPECT_GT(job["last_seq"].get<int>(), 100);
  auto events = client()->Get(("/v1/jobs/" + ids.front() + "/events?after=5").c_str());
  ASSERT_TRUE(events);
  EXPECT_NE(events->body.substr(0, events->body.find('\n')).find("\"seq\":6,"), std::string::npos)
      << events->body.substr(0, 200);
  EXPECT_NE(events->body.find("\"type\":\"end\""), std::string::npos);
  const json page = get_json("/v1/jobs/" + ids.front() + "/observables?limit=7");
  EXPECT_EQ(page["items"].size(), 7u);
  EXPECT_EQ(page["items"][0]["type"], "observables");
  EXPECT_EQ(get_json("/v1/jobs/" + ids.front() + "/analysis")["state"], "succeeded");
}

TEST_F(Reliability, LowDescriptorLimitNeverAnswers500NorLeavesHalfJobs) {
  start();
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &saved), 0);
  // Room for the test, the server's threads and a few connections, not for 2 per job.
  int used = 0;
  std::error_code ec;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/fd", ec)) ++used;
  rlimit low = saved;
  low.rlim_cur = static_cast<rlim_t>(used + 24);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
  std::set<std::string> accepted;
  int refused = 0, other = 0;
  for (int i = 0; i < 40; ++i) {
    auto r = post_json("/v1/jobs", load_scene());
    if (!r) continue;  // the client itself may be out of descriptors: not an answer
    if (r->status == 201)
      accepted.insert(json::parse(r->body)["id"].get<std::string>());
    else if (r->status == 503)
      ++refused;
    else
      ++other;
  }
  for (const auto& id : accepted) wait_for(id, {"succeeded", "failed"});
  // A restart under the same limit lists every acknowledged job (or refuses to start).
  service->stop();
  service.reset();
  config.port = 0;
  service = std::make_unique<Service>(config);
  std::string error;
  const bool started = service->start(error);
  setrlimit(RLIMIT_NOFILE, &saved);
  if (!started) {
    EXPECT_NE(error.find("Too many open files"), std::string::npos) << error;
    start();
  }
  EXPECT_EQ(other, 0) << "answers other than 201 or 503";
  std::set<std::string> on_disk;
  for (const auto& e : fs::directory_iterator(data_dir + "/jobs")) {
    on_disk.insert(e.path().filename().string());
  }
  EXPECT_EQ(on_disk, accepted) << refused << " refused";
  for (const auto& id : accepted) EXPECT_EQ(get_json("/v1/jobs/" + id)["state"], "succeeded");
}

TEST_F(Reliability, ExcessiveWorkIsRefusedAtSubmitNamingTheLimit) {
  start();
  auto expect_limit = [&](const json& scene, const std::string& limit, const std::string& pointer) {
    const json p = expect_problem(post_json("/v1/jobs", scene), 422, "limit-exceeded");
    ASSERT_TRUE(p.contains("limit")) << p.dump();
    EXPECT_EQ(p["limit"]["name"], limit) << p.dump();
    EXPECT_TRUE(has_pointer(p, pointer)) << p.dump();
  };
  json frames = load_scene();  // the largest scene, a frame every step
  frames["particles"]["count"] = 200000;
  frames["protocol"][1] = {{"stage", "shear"}, {"inertial_number", 1e-2}, {"steps", 100000000}};
  frames["output"]["frames_every"] = {{"steps", 1}};
  expect_limit(frames, "max_output_bytes", "/output");
  json stages = load_scene();                // 2000 stages of 1e8 steps
  const json shear = stages["protocol"][1];  // the strain intervals need a shear stage
  stages["protocol"] = json::array();
  for (int i = 0; i < 2000; ++i)
    stages["protocol"].push_back({{"stage", "relax"}, {"steps", 100000000}});
  stages["protocol"].push_back(shear);
  expect_limit(stages, "max_scene_steps", "/protocol/0");
  json slow = load_scene();  // strain 1e6 at a rate of 1e-12
  slow["protocol"][1] = {{"stage", "shear"}, {"shear_rate", 1e-12}, {"strain", 1e6}};
  expect_limit(slow, "max_scene_steps", "/protocol/1");
  json forever = load_scene();  // a run of time 1e300
  const json run = {{"stage", "run"}, {"time", 1e300}};
  forever["protocol"].insert(forever["protocol"].begin() + 1, run);
  expect_limit(forever, "max_scene_steps", "/protocol/1");
  // The service says what it allows.
  const json info = get_json("/v1/service-info");
  EXPECT_EQ(info["limits"]["max_scene_steps"], 1e9);
  EXPECT_EQ(info["limits"]["max_output_bytes"], 1e10);
  // And ordinary scenes still pass.
  EXPECT_FALSE(submit(load_scene()).empty());
}

TEST_F(Reliability, WallClockLimitFailsTheJobWithResourceLimit) {
  config.max_job_seconds = 1;
  start();
  const json job = wait_for(submit(long_scene()), {"succeeded", "failed"});
  EXPECT_EQ(job["state"], "failed");
  EXPECT_EQ(job["error"]["kind"], "resource_limit") << job["error"].dump();
  EXPECT_NE(job["error"]["message"].get<std::string>().find("--max-job-seconds"),
            std::string::npos);
}

TEST_F(Reliability, MaxDiskStopsTheJobThatOverflowsAndSparesEarlierOnes) {
  start();
  const std::string earlier = submit(load_scene());
  wait_for(earlier, {"succeeded"});
  service->stop();
  config.max_disk = DurableFile::tree_size(data_dir) + 300 * 1024;
  restart();
  json big = long_scene();
  big["output"]["frames_every"] = {{"strain", 0.001}};
  const json job = wait_for(submit(big), {"succeeded", "failed"}, 120);
  EXPECT_EQ(job["state"], "failed");
  EXPECT_EQ(job["error"]["kind"], "resource_limit") << job["error"].dump();
  EXPECT_NE(job["error"]["message"].get<std::string>().find("--max-disk"), std::string::npos);
  EXPECT_EQ(get_json("/v1/jobs/" + earlier)["state"], "succeeded");
  auto traj = client()->Get(("/v1/jobs/" + earlier + "/trajectory").c_str());
  ASSERT_TRUE(traj);
  EXPECT_EQ(traj->status, 200);
  EXPECT_EQ(traj->body.substr(1, 3), "HDF");
}

// A small file system of its own, so the disk can be filled without touching the host.
class FullDisk : public ServiceFixture {
 protected:
  std::string mount_point;
  bool mounted = false;
  void SetUp() override {
    ServiceFixture::SetUp();
    mount_point = data_dir;
    data_dir = mount_point + "/data";
    config.data_dir = data_dir;
    if (::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=6m") != 0) {
      GTEST_SKIP() << "cannot mount a tmpfs (needs root or CAP_SYS_ADMIN): "
                   << std::strerror(errno);
    }
    mounted = true;
  }
  void TearDown() override {
    if (service) service->stop();
    service.reset();
    if (mounted) ::umount2(mount_point.c_str(), MNT_DETACH);
    data_dir = mount_point;
    ServiceFixture::TearDown();
  }
  /// Fills the file system, leaving `leave` bytes.
  void fill(std::uint64_t leave = 0) const {
    std::ofstream out(mount_point + "/filler", std::ios::binary | std::ios::app);
    const std::string block(4096, 'x');
    while (true) {
      struct statvfs st {};
      ::statvfs(mount_point.c_str(), &st);
      if (static_cast<std::uint64_t>(st.f_bavail) * st.f_frsize <= leave + 4096) break;
      out.write(block.data(), static_cast<std::streamsize>(block.size()));
      out.flush();
      if (!out) break;
    }
  }
  void unfill() const { fs::remove(mount_point + "/filler"); }
  std::vector<std::string> leftovers() const {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(data_dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(".creating-", 0) == 0 || e.path().extension() == ".tmp")
        out.push_back(e.path().string());
    }
    return out;
  }
};

TEST_F(FullDisk, RefusesWith507StaysTrueOnDiskAndRestartsReadOnly) {
  start();
  const std::string done = submit(load_scene());
  wait_for(done, {"succeeded"});
  EXPECT_EQ(get_json("/readyz")["status"], "ready");

  // A running job when the disk fills: it fails with resource_limit, and says so on disk.
  const std::string running = submit(long_scene());
  wait_for(running, {"running"});
  fill();
  const json failed = wait_for(running, {"failed", "succeeded"}, 120);
  EXPECT_EQ(failed["state"], "failed");
  EXPECT_EQ(failed["error"]["kind"], "resource_limit") << failed["error"].dump();
  std::string status_text;
  DurableFile::read(data_dir + "/jobs/" + running + "/status.json", status_text);
  EXPECT_EQ(json::parse(status_text, nullptr, false).value("state", ""), "failed");

  // New work is refused with a clear problem, and nothing half-written is left.
  const json p = expect_problem(post_json("/v1/jobs", load_scene()), 507, "insufficient-storage");
  EXPECT_NE(p["detail"].get<std::string>().find("disk is full"), std::string::npos);
  expect_problem(client()->Get("/readyz"), 503, "storage-unavailable");
  EXPECT_TRUE(leftovers().empty());
  EXPECT_EQ(get_json("/healthz")["status"], "ok");

  // A restart on the full disk serves read-only instead of exiting.
  restart();
  EXPECT_EQ(get_json("/v1/jobs/" + done)["state"], "succeeded");
  EXPECT_EQ(get_json("/v1/jobs/" + running)["state"], "failed");
  auto traj = client()->Get(("/v1/jobs/" + done + "/trajectory").c_str());
  ASSERT_TRUE(traj);
  EXPECT_EQ(traj->status, 200);
  expect_problem(post_json("/v1/jobs", load_scene()), 503, "read-only");
  expect_problem(client()->Get("/readyz"), 503, "read-only");
  EXPECT_EQ(get_json("/v1/jobs")["jobs"].size(), 2u);
  EXPECT_TRUE(leftovers().empty());

  // Space again, and a restart: ready, and the failed job does not run again.
  unfill();
  restart();
  EXPECT_EQ(get_json("/readyz")["status"], "ready");
  EXPECT_EQ(get_json("/v1/jobs/" + running)["state"], "failed");
  EXPECT_FALSE(submit(load_scene()).empty());
}

TEST_F(FullDisk, ASweepCancelThatCannotBeStoredIs507AndChangesNothing) {
  start();
  json body = {{"scene", long_scene()},
               {"parameter", "/contact/rotation_threshold/mu_c"},
               {"values", {0.1, 0.2}}};
  auto r = post_json("/v1/sweeps", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const std::string id = json::parse(r->body)["id"];
  fill();
  {  // the last block too: a small sweep file could still fit in what fill() leaves
    std::ofstream last(mount_point + "/filler-last", std::ios::binary);
    const std::string block(4096, 'x');
    while (last.write(block.data(), static_cast<std::streamsize>(block.size())) && last.flush()) {
    }
  }
  // Before: 500 "internal", with the flag already set in memory.
  expect_problem(client()->Post(("/v1/sweeps/" + id + "/cancel").c_str()), 507,
                 "insufficient-storage");
  unfill();
  fs::remove(mount_point + "/filler-last");
  EXPECT_NE(get_json("/v1/sweeps/" + id)["state"],
            "cancelling");  // the refused cancel left no trace
  auto again = client()->Post(("/v1/sweeps/" + id + "/cancel").c_str());
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->status == 200 || again->status == 202) << again->body;
}

TEST_F(Reliability, NumberBeyondDoubleIs400WithItsPointer) {
  start();
  std::string body = load_scene().dump();
  const std::string key = "\"stiffness\":10000.0";
  ASSERT_NE(body.find(key), std::string::npos) << body;
  body.replace(body.find(key), key.size(), "\"stiffness\":1e400");
  auto r = client()->Post("/v1/jobs", body, "application/json");
  const json p = expect_problem(r, 400, "malformed-json");
  EXPECT_TRUE(has_pointer(p, "/contact/normal/stiffness")) << p.dump();
  const std::string sweep =
      R"({"scene":)" + load_scene().dump() +
      R"(,"parameter":"/contact/rotation_threshold/mu_c","values":[0.1,1e400]})";
  const json q = expect_problem(client()->Post("/v1/sweeps", sweep, "application/json"), 400,
                                "malformed-json");
  EXPECT_TRUE(has_pointer(q, "/values/1")) << q.dump();
}

TEST_F(Reliability, StreamPastTheEndOfAFinishedJobCloses) {
  start();
  const std::string id = submit(load_scene());
  wait_for(id, {"succeeded"});
  const int last = get_json("/v1/jobs/" + id)["last_seq"].get<int>();
  for (const std::string& query :
       {"?after=" + std::to_string(last), "?after=" + std::to_string(last + 50)}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = client()->Get(("/v1/jobs/" + id + "/events" + query).c_str());
    ASSERT_TRUE(r) << query;
    EXPECT_EQ(r->status, 200);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0)
        << query;
  }
  httplib::Headers last_id{{"Last-Event-ID", std::to_string(last)},
                           {"Accept", "text/event-stream"}};
  auto r = client()->Get(("/v1/jobs/" + id + "/events").c_str(), last_id);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  // The stream slots are free again (released as the responses finish).
  int active = -1;
  for (int i = 0; i < 20 && active != 0; ++i) {
    active = get_json("/v1/service-info")["streams"]["active"].get<int>();
    if (active != 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(active, 0);
}

TEST_F(Reliability, BearerSchemeIsCaseInsensitive) {
  config.token = "s3cret-token";
  start();
  auto c = std::make_unique<httplib::Client>("127.0.0.1", service->port());
  for (const char* scheme : {"Bearer", "bearer", "BEARER"}) {
    auto r = c->Get("/v1/jobs", {{"Authorization", std::string(scheme) + " s3cret-token"}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << scheme;
  }
  auto wrong = c->Get("/v1/jobs", {{"Authorization", "bearer wrong"}});
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  auto basic = c->Get("/v1/jobs", {{"Authorization", "Basic s3cret-token"}});
  ASSERT_TRUE(basic);
  EXPECT_EQ(basic->status, 401);
}

TEST_F(Reliability, OpenBindWithoutTokenWarns) {
  config.bind = "0.0.0.0";
  config.log_level = "warn";
  testing::internal::CaptureStderr();
  start();
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("open_without_token"), std::string::npos) << log;
  service->stop();
  config.bind = "127.0.0.1";
  testing::internal::CaptureStderr();
  restart();
  EXPECT_EQ(testing::internal::GetCapturedStderr().find("open_without_token"), std::string::npos);
}

TEST_F(Reliability, SweepWhoseCreationWasCutShortLeavesNoJobs) {
  start();
  const std::string plain = submit(load_scene());
  json sweep = {{"scene", long_scene()},
                {"parameter", "/contact/rotation_threshold/mu_c"},
                {"values", {0.1, 0.2, 0.3}}};
  auto r = post_json("/v1/sweeps", sweep);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const json created = json::parse(r->body);
  wait_for(plain, {"succeeded"});
  service->stop();
  // What a SIGKILL before the sweep document was written leaves: its jobs, no sweep.
  fs::remove(data_dir + "/sweeps/" + created["id"].get<std::string>() + ".json");
  restart();
  for (const auto& entry : created["jobs"]) {
    expect_problem(client()->Get(("/v1/jobs/" + entry["job_id"].get<std::string>()).c_str()), 404,
                   "job-not-found");
    EXPECT_FALSE(fs::exists(data_dir + "/jobs/" + entry["job_id"].get<std::string>()));
  }
  EXPECT_EQ(get_json("/v1/jobs/" + plain)["state"], "succeeded");
  EXPECT_EQ(get_json("/v1/service-info")["queue"]["length"], 0);
}

}  // namespace
}  // namespace shearcell::server::test

namespace shearcell::server::test {
namespace {

/// A connection from `source` (a loopback address) that sends a request line's first
/// byte and then nothing: a slow client.
int slow_connection(const std::string& source, int port) {
  const int fd = connect_from(source, port);
  if (fd >= 0) ::send(fd, "G", 1, MSG_NOSIGNAL);
  return fd;
}

TEST_F(Reliability, SlowClientsLoseTheirThreadsAndCannotStarveOthers) {
  config.http_threads = 8;
  config.max_streams = 2;
  config.header_timeout_s = 1;
  config.max_connections_per_client = 4;
  start();
  // 16 slow connections from four other addresses: each address keeps 4, the pool of 8
  // threads is theirs for at most the header deadline.
  std::vector<int> slow;
  for (int i = 0; i < 16; ++i)
    slow.push_back(slow_connection("127.0.0." + std::to_string(2 + i / 4), service->port()));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto t0 = std::chrono::steady_clock::now();
  auto r = client()->Get("/v1/jobs");
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_LT(waited, 3.0) << "a request waited behind slow clients";
  // Past the deadline the slow connections are closed by the server.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  const int closed = close_and_count_closed_by_server(slow);
  EXPECT_EQ(closed, 16);
  // A fifth connection from one address is refused at once with a problem.
  std::vector<int> held;
  for (int i = 0; i < 4; ++i) held.push_back(slow_connection("127.0.0.9", service->port()));
  // Pooled threads admit accepted sockets in any order: let the four be admitted first, so
  // that the one refused is the fifth (well inside the four's 1 s header deadline).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int extra = slow_connection("127.0.0.9", service->port());
  // Read only once the server has surely refused and closed: its "G" then sat unread on
  // the server's side, and a close with unread bytes sends a reset that can destroy the
  // reply before it is read (the server must drain before it closes).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  pollfd p{extra, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 2000), 1);
  char buf[512] = {};
  ::recv(extra, buf, sizeof buf - 1, 0);
  EXPECT_NE(std::string(buf).find("too-many-connections"), std::string::npos) << buf;
  ::close(extra);
  for (int fd : held) ::close(fd);
}

}  // namespace
}  // namespace shearcell::server::test

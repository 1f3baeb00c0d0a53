// GET /v1/jobs/{id}/frames/{k}: a stored frame of a real run, read back from the job's
// trajectory (while the job runs and after), and the errors of a bad or absent index.
#include <cmath>

#include "service_fixture.h"

namespace shearcell::server::test {
namespace {

class FramesApi : public ServiceFixture {};

// Centre distance of a contact's discs through the periodic, Lees-Edwards-shifted cell.
double contact_distance(const json& f, std::size_t i, std::size_t j) {
  const double lx = f["box"]["edges"][0], ly = f["box"]["edges"][1];
  const double offset = f["lees_edwards_offset"].get<double>();
  double dx = f["position"][j][0].get<double>() - f["position"][i][0].get<double>();
  double dy = f["position"][j][1].get<double>() - f["position"][i][1].get<double>();
  const double images = std::round(dy / ly);
  dy -= images * ly;
  dx -= images * offset;
  dx -= std::round(dx / lx) * lx;
  return std::hypot(dx, dy);
}

TEST_F(FramesApi, ServesEveryStoredFrameOfAFinishedJobConsistently) {
  start();
  const std::string id = submit(load_scene());
  ASSERT_EQ(wait_for(id, {"succeeded", "failed"})["state"], "succeeded");

  const json last = get_json("/v1/jobs/" + id + "/frames/-1");
  const std::int64_t count = last.value("frame_count", 0);
  ASSERT_GE(count, 2) << last.dump().substr(0, 300);
  EXPECT_EQ(last["index"], count - 1);
  EXPECT_EQ(last["job_id"], id);
  EXPECT_EQ(last["box"]["boundary"], "lees_edwards");
  // The last frame is taken at the end of the shear (strain 0.05 of small.json).
  ASSERT_TRUE(last["strain"].is_number()) << last["strain"];
  EXPECT_NEAR(last["strain"].get<double>(), 0.05, 1e-3);
  EXPECT_EQ(last, get_json("/v1/jobs/" + id + "/frames/" + std::to_string(count - 1)));

  const json first = get_json("/v1/jobs/" + id + "/frames/0");
  EXPECT_EQ(first["step"], 0);
  EXPECT_LT(first["step"].get<std::int64_t>(), last["step"].get<std::int64_t>());

  const std::size_t n = last["radius"].size();
  EXPECT_EQ(n, 64u);
  ASSERT_EQ(last["position"].size(), n);
  ASSERT_EQ(last["angular_velocity"].size(), n);
  ASSERT_EQ(last["kind"].size(), n);
  ASSERT_TRUE(last["blocked"].is_array());
  ASSERT_EQ(last["blocked"].size(), n);
  const double lx = last["box"]["edges"][0];
  for (std::size_t i = 0; i < n; ++i) {
    const double x = last["position"][i][0];
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, lx);
    // physics.md: a disc blocked by mu_c ends its step with omega = 0.
    if (last["blocked"][i] == 1) {
      EXPECT_EQ(last["angular_velocity"][i].get<double>(), 0.0) << i;
    }
  }
  const double offset = last["lees_edwards_offset"];
  EXPECT_GE(offset, 0.0);
  EXPECT_LT(offset, lx);

  // Contacts belong to the same frame as the positions: every listed pair overlaps.
  const json& c = last["contacts"];
  ASSERT_TRUE(c.is_object()) << "small.json stores contacts";
  ASSERT_GT(c["pair"].size(), n / 2);
  ASSERT_EQ(c["normal_force"].size(), c["pair"].size());
  ASSERT_EQ(c["tangential_force"].size(), c["pair"].size());
  for (std::size_t k = 0; k < c["pair"].size(); ++k) {
    const std::size_t i = c["pair"][k][0], j = c["pair"][k][1];
    ASSERT_LT(std::max(i, j), n);
    const double touch = last["radius"][i].get<double>() + last["radius"][j].get<double>();
    EXPECT_LT(contact_distance(last, i, j), touch * (1 + 1e-9)) << "contact " << k;
    EXPECT_GE(c["normal_force"][k].get<double>(), 0.0);
  }
}

TEST_F(FramesApi, OutOfRangeAndMalformedIndicesAreClearErrors) {
  start();
  const std::string id = submit(load_scene());
  ASSERT_EQ(wait_for(id, {"succeeded", "failed"})["state"], "succeeded");
  const std::int64_t count = get_json("/v1/jobs/" + id + "/frames/-1").value("frame_count", 0);
  ASSERT_GT(count, 0);

  for (const std::string& k :
       std::vector<std::string>{std::to_string(count), std::to_string(-count - 1), "99999"}) {
    const json p =
        expect_problem(client()->Get("/v1/jobs/" + id + "/frames/" + k), 404, "frame-not-found");
    const std::string detail = p.value("detail", "");
    EXPECT_NE(detail.find("out of range"), std::string::npos) << detail;
    EXPECT_NE(detail.find(std::to_string(count) + " frames"), std::string::npos) << detail;
    EXPECT_NE(detail.find("-1 for the latest"), std::string::npos) << detail;
  }
  const json bad =
      expect_problem(client()->Get("/v1/jobs/" + id + "/frames/last"), 400, "invalid-parameter");
  EXPECT_NE(bad.value("detail", "").find("-1 for the latest"), std::string::npos);
  expect_problem(client()->Get("/v1/jobs/j00000000000000000000/frames/-1"), 404, "job-not-found");
  const auto post = client()->Post("/v1/jobs/" + id + "/frames/0", "", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 405);
  EXPECT_EQ(post->get_header_value("Allow"), "GET");
}

// The frame is read from the trajectory the job's worker is still writing (SWMR, same
// process): answers are whole frames or a clear 404, never a torn read or a 500.
TEST_F(FramesApi, ReadsTheLatestFrameWhileTheJobRuns) {
  start();
  json scene = long_scene();
  scene["output"]["frames_every"] = {{"strain", 0.01}};
  const std::string id = submit(scene);
  wait_for(id, {"running"});
  int whole = 0;
  std::int64_t last_count = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (whole < 5 && std::chrono::steady_clock::now() < deadline) {
    auto r = client()->Get("/v1/jobs/" + id + "/frames/-1");
    ASSERT_TRUE(r);
    if (r->status == 404) {
      EXPECT_EQ(json::parse(r->body).value("type", ""), "/v1/problems/frame-not-found");
    } else {
      ASSERT_EQ(r->status, 200) << r->body;
      const json f = json::parse(r->body);
      EXPECT_EQ(f["position"].size(), f["radius"].size());
      EXPECT_EQ(f["blocked"].size(), f["radius"].size());
      EXPECT_GE(f["frame_count"].get<std::int64_t>(), last_count);
      if (f["frame_count"].get<std::int64_t>() > last_count) ++whole;
      last_count = f["frame_count"];
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_GE(whole, 3) << "frames did not grow while the job ran";
  client()->Post("/v1/jobs/" + id + "/cancel", "", "application/json");
  wait_for(id, {"cancelled", "succeeded", "failed"});
}

}  // namespace
}  // namespace shearcell::server::test

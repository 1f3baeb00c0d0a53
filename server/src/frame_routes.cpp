#include "frame_routes.h"

#include <httplib.h>

#include <charconv>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "http_helpers.h"
#include "shearcell/io/stored_frame.h"
#include "shearcell/server/job_manager.h"
#include "shearcell/server/problem.h"

namespace shearcell::server {
namespace {

/// The job's boundary type, from its stored scene (a finished job keeps no Scene in memory).
BoundaryType boundary_of(const Job& job) {
  nlohmann::json doc;
  {
    std::lock_guard lock(job.mutex);
    doc = job.scene_document_locked();
  }
  const auto type = doc.is_object() && doc.contains("boundary") && doc["boundary"].is_object()
                        ? doc["boundary"].value("type", "")
                        : std::string();
  for (const BoundaryType t : {BoundaryType::walls, BoundaryType::lees_edwards})
    if (type == to_string(t)) return t;
  return BoundaryType::periodic;
}

nlohmann::json frame_json(const Job& job, const io::StoredFrame& f) {
  const DiscState& d = f.snapshot.discs;
  const CellState& c = f.snapshot.cell;
  const BoundaryType boundary = boundary_of(job);
  const bool walls = boundary == BoundaryType::walls;
  nlohmann::json position = nlohmann::json::array();
  for (std::size_t i = 0; i < d.size(); ++i) position.push_back({d.x[i], d.y[i]});
  std::vector<int> kind(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) kind[i] = static_cast<int>(d.kind[i]);
  nlohmann::json box = {{"boundary", to_string(boundary)},
                        {"edges", {c.lx, walls ? c.top_y - c.bottom_y : c.ly}}};
  if (walls) {
    box["bottom_y"] = c.bottom_y;
    box["top_y"] = c.top_y;
  }
  nlohmann::json contacts;  // null when the scene stored none
  if (f.contacts) {
    nlohmann::json pair = nlohmann::json::array();
    for (std::size_t k = 0; k < f.contacts->i.size(); ++k)
      pair.push_back({f.contacts->i[k], f.contacts->j[k]});
    contacts = {{"pair", std::move(pair)},
                {"normal_force", f.contacts->normal_force},
                {"tangential_force", f.contacts->tangential_force},
                {"sliding", f.contacts->sliding}};
  }
  return {{"job_id", job.id},
          {"index", f.index},
          {"frame_count", f.frame_count},
          {"step", f.step},
          {"time", f.time},
          {"strain", f.strain ? nlohmann::json(*f.strain) : nlohmann::json()},
          {"box", std::move(box)},
          {"lees_edwards_offset",
           boundary == BoundaryType::lees_edwards ? nlohmann::json(c.le_offset) : nlohmann::json()},
          {"position", std::move(position)},
          {"radius", d.radius},
          {"kind", kind},
          {"angular_velocity", d.omega},
          {"blocked", f.has_blocked ? nlohmann::json(d.blocked) : nlohmann::json()},
          {"contacts", std::move(contacts)}};
}

}  // namespace

void install_frame_routes(httplib::Server& server, JobManager& jobs) {
  server.Get(R"(/v1/jobs/([^/]+)/frames/([^/]+))", [&jobs](const httplib::Request& req,
                                                           httplib::Response& res) {
    auto found = jobs.lookup(req.matches[1]);
    if (!found.ok()) return to_problem(found.error()).send(res);
    const std::shared_ptr<Job> job = found.value();
    const std::string text = req.matches[2];
    std::int64_t k = 0;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), k);
    if (ec != std::errc() || end != text.data() + text.size()) {
      Problem p = Problem::make(400, "invalid-parameter",
                                "k: '" + text.substr(0, 32) +
                                    "' is not a frame index; give an integer from 0, or -1 for "
                                    "the latest frame");
      p.errors.push_back({"", p.detail});
      return p.send(res);
    }
    const std::string path = (std::filesystem::path(job->dir) / "trajectory.h5").string();
    const JobState state = job->current_state();
    std::error_code exists_ec;
    if (!std::filesystem::exists(path, exists_ec))
      return send_problem(res, 404, "frame-not-found",
                          std::string("job is ") + to_string(state) +
                              " and has written no trajectory yet; retry once it runs");
    try {
      const io::StoredFrame f = io::read_stored_frame(path, k);
      res.status = 200;
      res.set_content(
          frame_json(*job, f).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
          "application/json");
    } catch (const io::FrameOutOfRange& e) {
      send_problem(res, 404, "frame-not-found",
                   std::string(e.what()) + "; job is " + to_string(state));
    } catch (const io::IoError& e) {
      // A trajectory whose writer has only begun its layout is not readable yet.
      if (!is_terminal(state))
        return send_problem(res, 404, "frame-not-found",
                            std::string("no frame is readable yet: ") + e.what());
      send_problem(res, 500, "internal", e.what());
    }
  });
}

}  // namespace shearcell::server

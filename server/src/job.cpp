#include "shearcell/server/job.h"

#include <chrono>
#include <filesystem>

#include "shearcell/json/scene_codec.h"

namespace shearcell::server {
namespace {
double now_unix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
nlohmann::json or_null(const std::string& s) {
  return s.empty() ? nlohmann::json() : nlohmann::json(s);
}
}  // namespace

nlohmann::json Job::status_locked() const {
  return {{"id", id},
          {"state", to_string(state)},
          {"created_at", created_at},
          {"created_unix", created_unix},
          {"started_at", started_at},
          {"started_unix", started_unix},
          {"finished_at", finished_at},
          {"finished_unix", finished_unix},
          {"tags", tags},
          {"idempotency_key", idempotency_key},
          {"body_hash", body_hash},
          {"sweep_id", sweep_id},
          {"packing_path", packing_path},
          {"progress", progress},
          {"error", error},
          {"summary", summary_locked()},
          {"resumes", resumes},
          {"interrupted", interrupted}};
}

void Job::release_finished_locked() {
  kept_scene_name = scene_name();
  events.release();
  scene_doc = nlohmann::json();
  scene = Scene{};
  summary = nlohmann::json();
  summary_on_disk = true;
}

nlohmann::json Job::summary_locked() const {
  if (!summary_on_disk) return summary;
  std::string text;
  if (!DurableFile::read((std::filesystem::path(dir) / "status.json").string(), text)) return {};
  auto doc = nlohmann::json::parse(text, nullptr, false);
  return doc.is_object() ? doc.value("summary", nlohmann::json()) : nlohmann::json();
}

nlohmann::json Job::scene_document_locked() const {
  if (!scene_doc.is_null()) return scene_doc;
  std::string text;
  if (!DurableFile::read((std::filesystem::path(dir) / "scene.json").string(), text)) return {};
  auto doc = nlohmann::json::parse(text, nullptr, false);
  return doc.is_discarded() ? nlohmann::json() : doc;
}

bool Job::load_scene_locked() {
  if (scene_doc.is_null()) scene_doc = scene_document_locked();
  json::ParsedScene parsed = json::parse_scene(scene_doc);
  if (!parsed.scene) return false;
  scene = std::move(*parsed.scene);
  return true;
}

nlohmann::json Job::scene_name() const {
  if (!scene_doc.is_object()) return kept_scene_name;  // released: the name was kept
  const auto it = scene_doc.find("name");
  return it != scene_doc.end() && it->is_string() ? *it : nlohmann::json();
}

JobState Job::current_state() const {
  std::lock_guard lock(mutex);
  return state;
}

nlohmann::json Job::to_json(bool full) const {
  std::lock_guard lock(mutex);
  nlohmann::json timings = {{"created_at", created_at},
                            {"started_at", or_null(started_at)},
                            {"finished_at", or_null(finished_at)}};
  if (started_unix > 0) {
    timings["queue_wait_s"] = started_unix - created_unix;
    timings["run_s"] = (finished_unix > 0 ? finished_unix : now_unix()) - started_unix;
  } else {
    timings["queue_wait_s"] = (finished_unix > 0 ? finished_unix : now_unix()) - created_unix;
    timings["run_s"] = nullptr;
  }
  const std::string base = "/v1/jobs/" + id;
  nlohmann::json j = {{"id", id},
                      {"state", to_string(state)},
                      {"created_at", created_at},
                      {"tags", tags},
                      {"scene_name", scene_name()},
                      {"sweep_id", or_null(sweep_id)},
                      {"progress", progress},
                      {"timings", timings},
                      {"error", error},
                      {"resumes", resumes},
                      {"last_seq", events.last_seq()},
                      {"links",
                       {{"self", base},
                        {"events", base + "/events"},
                        {"observables", base + "/observables"},
                        {"log", base + "/log"},
                        {"trajectory", base + "/trajectory"},
                        {"analysis", base + "/analysis"}}}};
  if (full) {
    j["scene"] = scene_document_locked();
    j["summary"] = summary_locked();
  }
  return j;
}

}  // namespace shearcell::server

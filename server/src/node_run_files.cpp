#include "shearcell/server/node_run_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>

#include "shearcell/json/scene_codec.h"
#include "shearcell/server/daemon_log.h"
#include "shearcell/server/failure_kind.h"

namespace shearcell::server {
namespace fs = std::filesystem;

namespace {

nlohmann::json failure_to_json(const Failure& f) {
  nlohmann::json j = {{"kind", f.kind}, {"message", f.message}, {"hint", f.hint}};
  if (f.step) j["step"] = *f.step;
  if (f.disc) j["disc"] = *f.disc;
  return j;
}

Failure failure_from_json(const nlohmann::json& j) {
  Failure f;
  // A kind no version of the service writes reads as internal, the message kept.
  f.kind = to_string(failure_kind_from_string(j.value("kind", "")).value_or(FailureKind::internal));
  f.message = j.value("message", "");
  f.hint = j.value("hint", "");
  if (j.contains("step") && j["step"].is_number_integer()) f.step = j["step"].get<std::int64_t>();
  if (j.contains("disc") && j["disc"].is_number_integer()) f.disc = j["disc"].get<std::int64_t>();
  return f;
}

const char* kind_name(RunOutcome::Kind k) {
  switch (k) {
    case RunOutcome::Kind::succeeded:
      return "succeeded";
    case RunOutcome::Kind::failed:
      return "failed";
    case RunOutcome::Kind::cancelled:
      return "cancelled";
    case RunOutcome::Kind::interrupted:
      return "interrupted";
  }
  return "failed";
}

}  // namespace

std::string NodeRunFiles::run_path(const std::string& job_dir) {
  return (fs::path(job_dir) / "run.json").string();
}

std::string NodeRunFiles::events_path(const std::string& job_dir, int attempt) {
  return (fs::path(job_dir) / ("node-" + std::to_string(attempt) + ".ndjson")).string();
}

std::string NodeRunFiles::exit_path(const std::string& job_dir, int attempt) {
  return (fs::path(job_dir) / ("exit-" + std::to_string(attempt) + ".json")).string();
}

std::string NodeRunFiles::partial_analysis_path(const std::string& job_dir) {
  return (fs::path(job_dir) / "analysis-partial.json").string();
}

void NodeRunFiles::write_run(const JobSpec& spec, int attempt, int threads) {
  const nlohmann::json doc = {{"id", spec.id},
                              {"attempt", attempt},
                              {"threads", threads},
                              {"scene_json", spec.scene_json},
                              {"packing_path", spec.packing_path},
                              {"resume", spec.resume},
                              {"logged_observables", spec.logged_observables}};
  DurableFile::write_atomic(run_path(spec.job_dir), doc.dump(2) + "\n");
}

std::optional<NodeRun> NodeRunFiles::read_run(const std::string& job_dir, std::string& error) {
  std::string text;
  const std::string path = run_path(job_dir);
  if (!DurableFile::read(path, text)) {
    error = "cannot read " + path + " (is the shared directory mounted on this node?)";
    return std::nullopt;
  }
  const auto doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("scene_json") ||
      !doc["scene_json"].is_string()) {
    error = path + " is not a run description written by shearcelld";
    return std::nullopt;
  }
  NodeRun run;
  run.spec.id = doc.value("id", "");
  run.spec.job_dir = job_dir;
  run.spec.scene_json = doc["scene_json"].get<std::string>();
  run.spec.packing_path = doc.value("packing_path", "");
  run.spec.resume = doc.value("resume", false);
  run.spec.logged_observables = doc.value("logged_observables", std::int64_t{0});
  run.attempt = doc.value("attempt", 1);
  run.threads = std::max(1, doc.value("threads", 1));
  const auto scene_doc = nlohmann::json::parse(run.spec.scene_json, nullptr, false);
  json::ParsedScene parsed = json::parse_scene(scene_doc);
  if (!parsed.scene) {
    error = path + ": the scene does not parse" +
            (parsed.errors.empty()
                 ? std::string()
                 : ": " + parsed.errors.front().pointer + ": " + parsed.errors.front().detail);
    return std::nullopt;
  }
  run.spec.scene = std::move(*parsed.scene);
  return run;
}

void NodeRunFiles::write_exit(const std::string& job_dir, int attempt, const RunOutcome& outcome) {
  nlohmann::json doc = {{"kind", kind_name(outcome.kind)},
                        {"step", outcome.cursor.step},
                        {"strain", outcome.cursor.strain},
                        {"summary", outcome.summary}};
  if (outcome.failure) doc["failure"] = failure_to_json(*outcome.failure);
  DurableFile::write_atomic(
      exit_path(job_dir, attempt),
      doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

std::optional<RunOutcome> NodeRunFiles::read_exit(const std::string& job_dir, int attempt) {
  std::string text;
  if (!DurableFile::read(exit_path(job_dir, attempt), text)) return std::nullopt;
  const auto doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return std::nullopt;
  RunOutcome out;
  const std::string kind = doc.value("kind", "failed");
  out.kind = kind == "succeeded"     ? RunOutcome::Kind::succeeded
             : kind == "cancelled"   ? RunOutcome::Kind::cancelled
             : kind == "interrupted" ? RunOutcome::Kind::interrupted
                                     : RunOutcome::Kind::failed;
  out.cursor.step = doc.value("step", std::int64_t{0});
  out.cursor.strain = doc.value("strain", 0.0);
  out.summary = doc.value("summary", nlohmann::json());
  if (doc.contains("failure") && doc["failure"].is_object())
    out.failure = failure_from_json(doc["failure"]);
  return out;
}

bool NodeEventWriter::open(const std::string& path) {
  return file_.open(path);
}

void NodeEventWriter::append(const std::string& type, nlohmann::json data) {
  const nlohmann::json doc = {
      {"seq", ++seq_}, {"type", type}, {"time", rfc3339_now()}, {"data", std::move(data)}};
  file_.append(doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

std::vector<Event> NodeEventReader::read_new() {
  std::vector<Event> out;
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return out;
  std::string chunk;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, static_cast<off_t>(offset_ + chunk.size()));
    if (n <= 0) break;
    chunk.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  std::size_t start = 0;
  for (std::size_t nl; (nl = chunk.find('\n', start)) != std::string::npos; start = nl + 1) {
    const std::string line = chunk.substr(start, nl - start);
    const auto doc = nlohmann::json::parse(line, nullptr, false);
    if (doc.is_discarded() || !doc.is_object()) continue;
    Event e;
    e.seq = doc.value("seq", std::int64_t{0});
    e.type = doc.value("type", "");
    e.time = doc.value("time", "");
    e.data = doc.value("data", nlohmann::json::object());
    out.push_back(std::move(e));
  }
  offset_ += start;
  return out;
}

}  // namespace shearcell::server

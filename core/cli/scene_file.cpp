#include "scene_file.h"

#include <cstdio>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace shearcell::cli {

SceneFile::SceneFile(const std::string& path) : path_(path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    read_error_ = "scene '" + path + "' is a directory; give a scene JSON file";
    return;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    read_error_ = "cannot read scene '" + path + "': " + std::strerror(errno);
    return;
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  text_ = buf.str();
  json::ParsedScene parsed = json::parse_scene(text_);
  errors_ = std::move(parsed.errors);
  if (parsed.from_job) {
    // A job id names a packing of the service's store, which the command line cannot see.
    errors_.push_back({"/particles/from_job",
                       "names a job of the service (shearcelld); the command line reads a "
                       "packing file: give particles.from_file"});
    return;
  }
  scene_ = std::move(parsed.scene);
  if (scene_ && scene_->particles.from_file) {
    const fs::path p(*scene_->particles.from_file);
    if (p.is_relative()) {
      scene_->particles.from_file = (fs::path(path).parent_path() / p).lexically_normal().string();
    }
  }
}

std::string SceneFile::error_report() const {
  std::string out;
  for (const auto& e : errors_) {
    out += path_ + ": " + (e.pointer.empty() ? "(document)" : e.pointer) + ": " + e.detail + "\n";
  }
  return out;
}

bool SceneFile::report_if_unusable() const {
  if (!read_error_.empty()) {
    std::fprintf(stderr, "shearcell: %s\n", read_error_.c_str());
    return true;
  }
  if (ok()) return false;
  std::fputs(error_report().c_str(), stderr);
  std::fprintf(stderr, "shearcell: %zu problem%s in %s\n", errors_.size(),
               errors_.size() == 1 ? "" : "s", path_.c_str());
  return true;
}

}  // namespace shearcell::cli

// A scene read from disk: its verbatim text (stored in trajectories), the validated Scene,
// or every validation error with its JSON Pointer. Relative from_file paths resolve against
// the scene file's folder, so a scene and its packing can move together.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "shearcell/json/scene_codec.h"
#include "shearcell/scene.h"

namespace shearcell::cli {

class SceneFile {
 public:
  /// Never throws: check read_error() (file unreadable), then ok() and errors().
  explicit SceneFile(const std::string& path);

  bool ok() const { return scene_.has_value(); }
  const std::string& path() const { return path_; }
  const std::string& text() const { return text_; }
  const Scene& scene() const { return *scene_; }
  const std::vector<json::FieldError>& errors() const { return errors_; }
  /// Set when the file could not be read at all (missing, unreadable).
  const std::string& read_error() const { return read_error_; }

  /// Every problem, one per line: "scene.json: /particles/count: must be > 0".
  std::string error_report() const;
  /// When the file cannot be used, prints why (the read error, or every problem and their
  /// count) to stderr and returns true.
  bool report_if_unusable() const;

 private:
  std::string path_, text_, read_error_;
  std::optional<Scene> scene_;
  std::vector<json::FieldError> errors_;
};

}  // namespace shearcell::cli

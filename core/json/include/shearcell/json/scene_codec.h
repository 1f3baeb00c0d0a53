// The JSON edge of the core: the one file that owns the scene's field names.
// Parsing checks syntax and types, then applies the core's scene rules (scene_rules.h:
// resolve_defaults, validate), and reports every problem at once, each with the JSON
// Pointer of the offending field; nothing here throws on bad input.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/observables.h"
#include "shearcell/scene.h"
#include "shearcell/scene_rules.h"
#include "shearcell/simulation.h"

namespace shearcell::json {

/// One validation problem: where (RFC 6901 pointer into the submitted document), what
/// (e.g. "must be > 0"; unknown fields: "unknown field; did you mean 'x'?"), and its kind
/// (a limit or not). The codec's own (syntax, types) and the core's rules share it.
using FieldError = shearcell::SceneError;
using SceneLimits = shearcell::SceneLimits;

struct ParsedScene {
  std::optional<Scene> scene;  ///< set iff errors is empty
  /// particles.from_job: the packing of a service job, which only the service can find
  /// (it passes it to run::make_simulation as a PackingSource); the scene then says
  /// particles.external_packing. Not part of the engine's Scene.
  std::optional<std::string> from_job;
  std::vector<FieldError> errors;  ///< every problem found, in document order
};

/// Parses text (malformed JSON is one error at pointer "" with the parser's position).
ParsedScene parse_scene(const std::string& text, const SceneLimits& limits = {});
ParsedScene parse_scene(const nlohmann::json& doc, const SceneLimits& limits = {});
/// Text given as a literal: without this, "..." converts to both string and json.
inline ParsedScene parse_scene(const char* text, const SceneLimits& limits = {}) {
  return parse_scene(std::string(text), limits);
}

/// The scene with every default made explicit (what the run actually uses); from_job
/// (ParsedScene::from_job) is written back as particles.from_job.
nlohmann::json to_json(const Scene& scene,
                       const std::optional<std::string>& from_job = std::nullopt);

nlohmann::json to_json(const ObservableRecord& record);  ///< trajectory.md names
nlohmann::json to_json(const Progress& progress);        ///< service.md progress object
nlohmann::json to_json(const RunInfo& info);
nlohmann::json to_json(const Failure& failure);  ///< {kind, message, step?, disc?, hint?}
nlohmann::json to_json(const RunDiagnostics& diagnostics);        ///< without the warnings
nlohmann::json warnings_json(const RunDiagnostics& diagnostics);  ///< [{code, message, parameter}]

/// Non-finite doubles are never written as bare JSON: this returns false when any number in
/// the document is NaN or infinite (callers treat that as numerical_instability).
bool all_finite(const nlohmann::json& doc);

}  // namespace shearcell::json

// Fuzz target: the scene codec's public entry points, as the service uses them. Any text
// goes through parse_scene (the parser and validator in one); a scene it accepts must
// survive the round trip through to_json (the explicit form the run stores), and the
// service's work estimate must not trap on it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_targets.h"
#include "shearcell/json/scene_codec.h"
#include "shearcell/work_estimate.h"

namespace shearcell::fuzz {

int scene_codec_input(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const json::ParsedScene parsed = json::parse_scene(text);
  if (parsed.scene.has_value() != parsed.errors.empty()) {
    std::fprintf(stderr, "parse_scene: a scene with errors, or neither\n");
    std::abort();
  }
  for (const auto& error : parsed.errors) {
    // Pointers are RFC 6901: empty (the document) or starting with '/'.
    if (!error.pointer.empty() && error.pointer.front() != '/') {
      std::fprintf(stderr, "parse_scene: pointer '%s' is not a JSON Pointer\n",
                   error.pointer.c_str());
      std::abort();
    }
  }
  if (!parsed.scene) return 0;
  (void)estimate_work(*parsed.scene);
  const nlohmann::json explicit_form = json::to_json(*parsed.scene, parsed.from_job);
  const json::ParsedScene again = json::parse_scene(explicit_form);
  if (!again.scene) {
    std::fprintf(stderr, "to_json gave a scene parse_scene refuses: %s at '%s'\n%s\n",
                 again.errors.front().detail.c_str(), again.errors.front().pointer.c_str(),
                 explicit_form.dump().c_str());
    std::abort();
  }
  return 0;
}

}  // namespace shearcell::fuzz

SHEARCELL_FUZZ_TARGET(shearcell::fuzz::scene_codec_input)

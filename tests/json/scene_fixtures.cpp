#include "scene_fixtures.h"

#include <fstream>
#include <sstream>

namespace shearcell::json::testing {

nlohmann::json walls_scene() {
  return nlohmann::json::parse(R"({
    "name": "walls",
    "particles": {"count": 64, "radius": {"distribution": "uniform_mass", "min": 0.25, "max": 1.0}},
    "contact": {
      "normal": {"model": "hertz", "stiffness": 1e4, "damping": 50},
      "tangential": {"stiffness": 8e3, "damping": 25, "mu_static": 0.4, "mu_dynamic": 0.32},
      "rolling": {"stiffness": 2e3, "damping": 10, "mu_static": 0.1, "mu_dynamic": 0.08},
      "rotation_threshold": {"mu_c": 0.5}
    },
    "boundary": {"type": "walls", "confining_pressure": 1.0},
    "protocol": [
      {"stage": "compress", "until": {"kinetic_energy_per_disc": 1e-9}},
      {"stage": "shear", "inertial_number": 1e-3, "strain": 1.0}
    ]
  })");
}

nlohmann::json listed_scene() {
  return nlohmann::json::parse(R"({
    "particles": {"density": 2.0, "discs": [
      {"position": [4, 5], "radius": 0.5, "velocity": [1, 0]},
      {"position": [6, 5], "radius": 0.5, "velocity": [-1, 0], "angular_velocity": 0.5}
    ]},
    "contact": {"normal": {"model": "linear", "stiffness": 1e4}},
    "boundary": {"type": "periodic", "box": [10, 10]},
    "protocol": [{"stage": "run", "steps": 100}]
  })");
}

nlohmann::json packing_scene() {
  return nlohmann::json::parse(R"({
    "name": "sweep-point",
    "seed": 7,
    "particles": {"from_file": "prep.ckpt", "frame": 3},
    "contact": {
      "normal": {"stiffness": 1e4},
      "tangential": {"stiffness": 8e3, "mu_static": 0.4},
      "rolling": {"stiffness": 2e3, "mu_static": 0.1},
      "rotation_threshold": {"mu_c": 0.2}
    },
    "boundary": {"type": "lees_edwards", "confining_pressure": 1.0,
                 "barostat": {"mass": 10.0, "damping": 1.0}},
    "protocol": [
      {"stage": "compress", "until": {"kinetic_energy_per_disc": 1e-8, "pressure_tolerance": 0.01},
       "solid_fraction": 0.8, "max_steps": 100000,
       "contact": {"normal": {"model": "linear", "stiffness": 5e3, "damping": 1},
                   "tangential": null, "rolling": null, "rotation_threshold": null}},
      {"stage": "relax", "until": {"kinetic_energy_per_disc": 1e-9}, "max_steps": 5000},
      {"stage": "shear", "shear_rate": 0.01, "steps": 1000,
       "contact": {"tangential": {"stiffness": 1e4, "damping": 2, "mu_static": 0.5, "mu_dynamic": 0.5},
                   "rolling": {"stiffness": 1e3, "mu_static": 0.0},
                   "rotation_threshold": {"mu_c": 1.0}}},
      {"stage": "shear", "inertial_number": 1e-3, "strain": 0.5},
      {"stage": "relax", "steps": 10},
      {"stage": "run", "time": 2.5}
    ],
    "integration": {"preset": "accurate", "characteristic_overlap": 0.01, "max_overlap": 0.2,
                    "skin": 0.3},
    "output": {
      "observables_every": {"strain": 0.01},
      "frames_every": {"time": 1.5},
      "checkpoint_every": {"seconds": 60},
      "fields": ["position", "force", "torque", "contacts", "kind"]
    }
  })");
}

std::string read_api_file(const std::string& relative_path) {
  std::ifstream in(std::string(SHEARCELL_API_DIR) + "/" + relative_path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<FieldError> errors_of(const nlohmann::json& doc, const SceneLimits& limits) {
  return parse_scene(doc, limits).errors;
}

Scene scene_of(const nlohmann::json& doc) {
  auto parsed = parse_scene(doc);
  EXPECT_TRUE(parsed.errors.empty()) << describe(parsed.errors);
  EXPECT_TRUE(parsed.scene.has_value());
  return parsed.scene.value_or(Scene{});
}

std::string describe(const std::vector<FieldError>& errors) {
  std::string text;
  for (const auto& e : errors) text += "  '" + e.pointer + "': " + e.detail + "\n";
  return text.empty() ? "  (no errors)\n" : text;
}

::testing::AssertionResult has_error(const std::vector<FieldError>& errors,
                                     const std::string& pointer, const std::string& detail_part) {
  for (const auto& e : errors) {
    if (e.pointer == pointer && e.detail.find(detail_part) != std::string::npos) {
      return ::testing::AssertionSuccess();
    }
  }
  return ::testing::AssertionFailure()
         << "no error at '" << pointer << "' containing '" << detail_part << "'; errors:\n"
         << describe(errors);
}

}  // namespace shearcell::json::testing

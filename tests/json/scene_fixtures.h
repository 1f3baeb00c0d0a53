// Small valid scenes that tests start from and break one field at a time, and an
// assertion that names every error when the expected one is missing.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shearcell/json/scene_codec.h"

namespace shearcell::json::testing {

/// Generated discs between walls, the full contact model, compress then shear.
nlohmann::json walls_scene();
/// Two listed discs in a periodic box, linear contacts, one run stage.
nlohmann::json listed_scene();
/// A packing under Lees-Edwards with a barostat, every stage kind, every output interval
/// and stage contact overrides naming every block.
nlohmann::json packing_scene();

/// The text of a file under api/.
std::string read_api_file(const std::string& relative_path);

/// Errors of a document (empty when valid).
std::vector<FieldError> errors_of(const nlohmann::json& doc, const SceneLimits& limits = {});
/// The scene of a document that must be valid (fails the test otherwise).
Scene scene_of(const nlohmann::json& doc);

/// Passes when some error has exactly this pointer and a detail containing `detail_part`.
::testing::AssertionResult has_error(const std::vector<FieldError>& errors,
                                     const std::string& pointer, const std::string& detail_part);
std::string describe(const std::vector<FieldError>& errors);

}  // namespace shearcell::json::testing

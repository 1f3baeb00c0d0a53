// Robustness: valid scenes with one node replaced by an arbitrary value, or cut short as
// text, never make the codec throw; every error points into the document (or at the
// member that is missing); and whatever it accepts round-trips.
#include <gtest/gtest.h>

#include <random>

#include "scene_equality.h"
#include "scene_fixtures.h"

namespace shearcell::json::testing {
namespace {

using nlohmann::json;

std::vector<json::json_pointer> every_pointer(const json& doc) {
  std::vector<json::json_pointer> pointers;
  const json leaves = doc.flatten();
  for (const auto& [path, value] : leaves.items()) {
    json::json_pointer pointer(path);
    // flatten() lists leaves; their containers are candidates too.
    for (json::json_pointer p = pointer; !p.empty(); p = p.parent_pointer()) pointers.push_back(p);
  }
  return pointers;
}

::testing::AssertionResult points_into(const json& doc, const FieldError& error) {
  if (error.pointer.empty()) return ::testing::AssertionSuccess();
  const json::json_pointer pointer(error.pointer);
  if (doc.contains(pointer) || doc.contains(pointer.parent_pointer())) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "'" << error.pointer << "' (" << error.detail << ") is not in the document";
}

TEST(SceneMutation, ArbitraryValuesNeverThrowAndErrorsPointIntoTheDocument) {
  const std::vector<json> pool{nullptr,
                               -1,
                               0,
                               1.5,
                               1e300,
                               -1e300,
                               18446744073709551615ull,
                               INT64_MIN,
                               "x",
                               "",
                               true,
                               json::array(),
                               json::array({1, 2}),
                               json::object(),
                               json({{"zz", 1}}),
                               std::numeric_limits<double>::quiet_NaN()};
  std::mt19937_64 random(12345);
  int accepted = 0, rejected = 0;
  for (const json& base : {walls_scene(), listed_scene(), packing_scene()}) {
    const auto pointers = every_pointer(base);
    for (int trial = 0; trial < 600; ++trial) {
      json doc = base;
      const auto& where = pointers[random() % pointers.size()];
      if (random() % 4 == 0 && doc.at(where.parent_pointer()).is_object()) {
        doc.at(where.parent_pointer()).erase(where.back());
      } else {
        doc[where] = pool[random() % pool.size()];
      }
      ParsedScene parsed;
      ASSERT_NO_THROW(parsed = parse_scene(doc)) << doc.dump();
      EXPECT_EQ(parsed.scene.has_value(), parsed.errors.empty());
      for (const auto& error : parsed.errors) EXPECT_TRUE(points_into(doc, error)) << doc.dump();
      if (parsed.scene) {
        ++accepted;
        const auto again = parse_scene(to_json(*parsed.scene, parsed.from_job));
        ASSERT_TRUE(again.scene.has_value()) << describe(again.errors) << doc.dump();
        EXPECT_EQ(first_difference(*parsed.scene, *again.scene), "") << doc.dump();
      } else {
        ++rejected;
      }
    }
  }
  // Both outcomes must occur, or the mutations test nothing.
  EXPECT_GT(accepted, 50);
  EXPECT_GT(rejected, 500);
}

TEST(SceneMutation, TruncatedTextIsOneMalformedJsonError) {
  const std::string text = packing_scene().dump(2);
  for (std::size_t cut = 0; cut + 1 < text.size(); cut += 7) {
    const auto parsed = parse_scene(text.substr(0, cut));
    ASSERT_EQ(parsed.errors.size(), 1u) << cut;
    EXPECT_EQ(parsed.errors[0].pointer, "");
    EXPECT_NE(parsed.errors[0].detail.find("malformed JSON at byte"), std::string::npos);
  }
}

TEST(SceneMutation, AnInvalidBoundaryValueIsReportedOnce) {
  auto doc = walls_scene();
  doc["boundary"]["confining_pressure"] = -1;
  const auto errors = errors_of(doc);
  EXPECT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_TRUE(has_error(errors, "/boundary/confining_pressure", "must be > 0, got -1"));
}

TEST(SceneMutation, AMissingBoundaryIsReportedOnce) {
  auto doc = walls_scene();
  doc.erase("boundary");
  doc["output"] = {{"observables_every", {{"strain", 0.01}}}};
  const auto errors = errors_of(doc);
  EXPECT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_TRUE(has_error(errors, "/boundary", "required"));
}

}  // namespace
}  // namespace shearcell::json::testing

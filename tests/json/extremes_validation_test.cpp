// The extremes of issue 11 at validation: what is refused names the field (JSON Pointer) and
// the limit, as the service's 422 does; what the engine can run is accepted.
#include <gtest/gtest.h>

#include "scene_fixtures.h"

namespace shearcell::json::testing {
namespace {

using nlohmann::json;

TEST(ExtremesValidation, TimeStepBeyondItsLimitNamesFieldAndLimit) {
  json doc = walls_scene();
  doc["integration"] = {{"dt_fraction", 0.6}};
  EXPECT_TRUE(has_error(errors_of(doc), "/integration/dt_fraction", "(0, 0.5], got 0.6"));
  doc["integration"] = {{"dt", -1e-3}};
  EXPECT_TRUE(has_error(errors_of(doc), "/integration/dt", "> 0"));
  doc["integration"] = {{"dt_fraction", 0.5}};
  EXPECT_TRUE(errors_of(doc).empty()) << describe(errors_of(doc));
}

TEST(ExtremesValidation, OverlapLimitDefaultsToDiscsPassingThrough) {
  json doc = walls_scene();
  EXPECT_EQ(scene_of(doc).integration.max_overlap, 1.0);
  doc["integration"] = {{"max_overlap", 1.5}};
  EXPECT_TRUE(has_error(errors_of(doc), "/integration/max_overlap", "(0, 1], got 1.5"));
}

TEST(ExtremesValidation, CoincidentCentresAreRefusedAtTheSecondDisc) {
  json doc = listed_scene();
  doc["particles"]["discs"][1]["position"] = {4, 5};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/discs/1/position", "same centre as disc 0"));
}

TEST(ExtremesValidation, DiscFarOutsideTheBoxIsRefused) {
  json doc = listed_scene();
  doc["particles"]["discs"][0]["position"] = {4, 1e6};
  EXPECT_TRUE(has_error(errors_of(doc), "/particles/discs/0/position", "outside the box"));
}

TEST(ExtremesValidation, ExtremeButRunnableValuesAreAccepted) {
  json doc = walls_scene();
  doc["contact"]["rotation_threshold"]["mu_c"] = 1e6;
  doc["contact"]["tangential"]["mu_static"] = 10;
  doc["contact"]["tangential"]["mu_dynamic"] = 8;
  doc["contact"]["rolling"]["mu_static"] = 10;
  doc["contact"]["rolling"]["mu_dynamic"] = 0;
  EXPECT_TRUE(errors_of(doc).empty()) << describe(errors_of(doc));
  for (double pressure : {1e-6, 1e6}) {
    json d = walls_scene();
    d["boundary"]["confining_pressure"] = pressure;
    EXPECT_TRUE(errors_of(d).empty()) << pressure << describe(errors_of(d));
  }
  for (double inertial : {1e-5, 1.0}) {
    json d = walls_scene();
    d["protocol"][1]["inertial_number"] = inertial;
    EXPECT_TRUE(errors_of(d).empty()) << inertial << describe(errors_of(d));
  }
  json zero = walls_scene();
  zero["contact"]["tangential"]["mu_static"] = 0;
  zero["contact"]["tangential"]["mu_dynamic"] = 0;
  zero["contact"]["normal"]["damping"] = 0;
  EXPECT_TRUE(errors_of(zero).empty()) << describe(errors_of(zero));
  json poly = walls_scene();
  poly["particles"]["radius"] = {{"distribution", "uniform_mass"}, {"min", 0.1}, {"max", 1.0}};
  EXPECT_TRUE(errors_of(poly).empty()) << describe(errors_of(poly));
  json one = listed_scene();
  one["particles"]["discs"].erase(1);
  EXPECT_TRUE(errors_of(one).empty()) << describe(errors_of(one));
}

TEST(ExtremesValidation, NegativeOrZeroPhysicalScalesNameTheirField) {
  json doc = walls_scene();
  doc["boundary"]["confining_pressure"] = 0;
  doc["contact"]["normal"]["stiffness"] = -1;
  doc["contact"]["tangential"]["mu_static"] = -0.1;
  const auto errors = errors_of(doc);
  EXPECT_TRUE(has_error(errors, "/boundary/confining_pressure", ">")) << describe(errors);
  EXPECT_TRUE(has_error(errors, "/contact/normal/stiffness", ">")) << describe(errors);
  EXPECT_TRUE(has_error(errors, "/contact/tangential/mu_static", ">=")) << describe(errors);
}

}  // namespace
}  // namespace shearcell::json::testing

// JSON of what a run reports: observable records, progress, run info, failures.
#include <gtest/gtest.h>

#include <limits>

#include "shearcell/json/scene_codec.h"

namespace shearcell::json {
namespace {

using nlohmann::json;

TEST(RunReportCodec, ObservableRecordHasEveryNameAndTensorsAsRows) {
  ObservableRecord record;
  record.step = 120;
  record.time = 0.06;
  record.strain = 0.25;
  record.stage = "shear";
  record.stage_index = 1;
  record.stress = {{{1.0, 0.3}, {0.2, 1.1}}};
  record.mu_star = 0.29;
  const json out = to_json(record);
  EXPECT_EQ(out["step"], 120);
  EXPECT_EQ(out["time"], 0.06);
  EXPECT_EQ(out["strain"], 0.25);
  EXPECT_EQ(out["stage"], "shear");
  EXPECT_EQ(out["stage_index"], 1);
  EXPECT_EQ(out["kind"], "instantaneous");
  EXPECT_EQ(out["mu_star"], 0.29);
  EXPECT_EQ(out["stress"], json::parse("[[1.0, 0.3], [0.2, 1.1]]"));  // [[xx, xy], [yx, yy]]
  record.for_each_scalar(
      [&](const char* name, double) { EXPECT_TRUE(out.contains(name)) << name; });
  record.for_each_tensor([&](const char* name, const Mat2&) {
    ASSERT_TRUE(out.contains(name)) << name;
    EXPECT_EQ(out[name].size(), 2u);
  });
  record.interval_mean = true;
  EXPECT_EQ(to_json(record)["kind"], "interval_mean");
}

TEST(RunReportCodec, ProgressUsesServiceNamesAndNullForUnknownEta) {
  Progress progress;
  progress.stage = "compress";
  progress.step = 10;
  progress.total_steps = 100;
  progress.fraction = 0.1;
  progress.steps_per_second = 1e4;
  json out = to_json(progress);
  for (const char* name : {"stage", "step", "total_steps", "strain", "target_strain", "fraction",
                           "sim_time", "wall_elapsed_s", "steps_per_second", "eta_s"}) {
    EXPECT_TRUE(out.contains(name)) << name;
  }
  EXPECT_TRUE(out["eta_s"].is_null());
  EXPECT_EQ(out["total_steps"], 100);
  progress.eta_s = 12.5;
  EXPECT_EQ(to_json(progress)["eta_s"], 12.5);
}

TEST(RunReportCodec, RunInfo) {
  RunInfo info;
  info.t_c = 0.05;
  info.dt = 0.001;
  info.dt_over_t_c = 0.02;
  info.disc_count = 1100;
  info.free_disc_count = 1024;
  info.contact_laws = "hertz+tangential";
  info.warnings = {"reset = omega_only ..."};
  info.time_step_mode = "tangential";
  info.time_step_period = 0.02;
  info.t_tangential = 0.02;
  const json out = to_json(info);
  EXPECT_EQ(out["t_c"], 0.05);
  EXPECT_EQ(out["free_disc_count"], 1024);
  EXPECT_EQ(out["contact_laws"], "hertz+tangential");
  EXPECT_EQ(out["time_step_mode"], "tangential");
  EXPECT_EQ(out["t_tangential"], 0.02);
  EXPECT_EQ(out["t_rolling"], 0.0);
  EXPECT_EQ(out["warnings"], json::array({"reset = omega_only ..."}));
  EXPECT_EQ(out.size(), 12u);
}

TEST(RunReportCodec, DiagnosticsAndWarnings) {
  RunDiagnostics d;
  d.steps_per_period = 5;
  d.period_mode = "tangential";
  d.energy.residual = 0.2;
  d.max_overlap = 0.3;
  d.warnings.push_back({"steps_per_period", "only 5 steps", "/integration/dt_fraction"});
  const json out = to_json(d);
  EXPECT_EQ(out["steps_per_period"], 5.0);
  EXPECT_EQ(out["energy_balance"]["relative_residual"], 0.2);
  EXPECT_EQ(out["max_overlap"], 0.3);
  const json warnings = warnings_json(d);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0]["parameter"], "/integration/dt_fraction");
  EXPECT_EQ(warnings[0]["code"], "steps_per_period");
  EXPECT_TRUE(warnings_json(RunDiagnostics{}).is_array());
}

TEST(RunReportCodec, FailureWritesOptionalMembersOnlyWhenSet) {
  Failure failure{"numerical_instability", "overlap above 0.1 R_ij", std::nullopt, std::nullopt,
                  ""};
  json out = to_json(failure);
  EXPECT_EQ(out, json({{"kind", "numerical_instability"}, {"message", "overlap above 0.1 R_ij"}}));
  failure.step = 500;
  failure.disc = 17;
  failure.hint = "reduce dt_fraction";
  out = to_json(failure);
  EXPECT_EQ(out["step"], 500);
  EXPECT_EQ(out["disc"], 17);
  EXPECT_EQ(out["hint"], "reduce dt_fraction");
}

TEST(RunReportCodec, AllFiniteFindsNonFiniteNumbersAnywhere) {
  EXPECT_TRUE(all_finite(json::parse(R"({"a": [1, 2.5, {"b": -3e300}], "c": "nan"})")));
  json doc = json::parse(R"({"a": [1, {"b": [0.5]}]})");
  doc["a"][1]["b"].push_back(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(all_finite(doc));
  doc["a"][1]["b"][1] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(all_finite(doc));
  ObservableRecord record;
  EXPECT_TRUE(all_finite(to_json(record)));
  record.fabric[1][0] = -std::numeric_limits<double>::infinity();
  EXPECT_FALSE(all_finite(to_json(record)));
  EXPECT_TRUE(all_finite(json(nullptr)));
}

}  // namespace
}  // namespace shearcell::json

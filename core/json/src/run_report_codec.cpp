// What a run reports, as JSON: observable records (names from ObservableRecord's
// for_each_*, the one list trajectory files also use), progress, run info and failures
// (service.md names).
#include <cmath>
#include <vector>

#include "shearcell/json/scene_codec.h"

namespace shearcell::json {
namespace {

nlohmann::json write_tensor(const Mat2& m) {
  return nlohmann::json::array({{m[0][0], m[0][1]}, {m[1][0], m[1][1]}});
}

}  // namespace

nlohmann::json to_json(const ObservableRecord& record) {
  nlohmann::json out{{"step", record.step},
                     {"time", record.time},
                     {"strain", record.strain},
                     {"stage", record.stage},
                     {"stage_index", record.stage_index},
                     {"kind", record.interval_mean ? "interval_mean" : "instantaneous"}};
  record.for_each_scalar([&](const char* name, double value) { out[name] = value; });
  record.for_each_tensor(
      [&](const char* name, const Mat2& value) { out[name] = write_tensor(value); });
  return out;
}

nlohmann::json to_json(const Progress& progress) {
  return {{"stage", progress.stage},
          {"stage_index", progress.stage_index},
          {"stage_count", progress.stage_count},
          {"step", progress.step},
          {"total_steps", progress.total_steps},
          {"strain", progress.strain},
          {"target_strain", progress.target_strain},
          {"fraction", progress.fraction},
          {"sim_time", progress.sim_time},
          {"wall_elapsed_s", progress.wall_elapsed_s},
          {"steps_per_second", progress.steps_per_second},
          // A negative estimate means "unknown", which JSON says with null.
          {"eta_s", progress.eta_s < 0 ? nlohmann::json(nullptr) : nlohmann::json(progress.eta_s)}};
}

nlohmann::json to_json(const RunInfo& info) {
  return {{"t_c", info.t_c},
          {"dt", info.dt},
          {"dt_over_t_c", info.dt_over_t_c},
          {"time_step_mode", info.time_step_mode},
          {"time_step_period", info.time_step_period},
          {"t_tangential", info.t_tangential},
          {"t_rolling", info.t_rolling},
          {"t_damping", info.t_damping},
          {"disc_count", info.disc_count},
          {"free_disc_count", info.free_disc_count},
          {"contact_laws", info.contact_laws},
          {"warnings", info.warnings}};
}

nlohmann::json to_json(const Failure& failure) {
  nlohmann::json out{{"kind", failure.kind}, {"message", failure.message}};
  if (failure.step) out["step"] = *failure.step;
  if (failure.disc) out["disc"] = *failure.disc;
  if (!failure.hint.empty()) out["hint"] = failure.hint;
  return out;
}

nlohmann::json to_json(const RunDiagnostics& d) {
  const EnergyBalance& e = d.energy;
  return {{"steps_per_period", d.steps_per_period},
          {"period_mode", d.period_mode},
          {"time_step_mode", d.time_step_mode},
          {"energy_balance",
           {{"boundary_work", e.boundary_work},
            {"kinetic_change", e.kinetic_change},
            {"elastic_change", e.elastic_change},
            {"dissipation", e.dissipation},
            {"scale", e.scale},
            {"relative_residual", e.residual},
            {"steps", e.steps}}},
          {"max_overlap", d.max_overlap},
          {"mean_overlap", d.mean_overlap},
          {"large_overlap_fraction", d.large_overlap_fraction},
          {"sliding_fraction", d.sliding_fraction},
          {"records", d.records},
          {"from_step", d.from_step}};
}

nlohmann::json warnings_json(const RunDiagnostics& d) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& w : d.warnings)
    out.push_back({{"code", w.code}, {"message", w.message}, {"parameter", w.parameter}});
  return out;
}

bool all_finite(const nlohmann::json& doc) {
  // An explicit stack: documents handed in may nest deeper than the call stack allows.
  std::vector<const nlohmann::json*> pending{&doc};
  while (!pending.empty()) {
    const nlohmann::json* value = pending.back();
    pending.pop_back();
    if (value->is_number_float() && !std::isfinite(value->get<double>())) return false;
    if (value->is_structured()) {
      for (const auto& child : *value) pending.push_back(&child);
    }
  }
  return true;
}

}  // namespace shearcell::json

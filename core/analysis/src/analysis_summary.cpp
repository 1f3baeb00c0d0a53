#include "shearcell/analysis/analysis_summary.h"

#include <cmath>

namespace shearcell::analysis {
namespace {

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}

nlohmann::json to_json(const Estimate& e) {
  return {{"mean", number(e.mean)},
          {"error", number(e.error)},
          {"stddev", number(e.stddev)},
          {"samples", e.samples}};
}

nlohmann::json to_json(const Distribution& d) {
  nlohmann::json j = {{"x", numbers(d.bin_centers)},
                      {"density", numbers(d.density)},
                      {"alpha", number(d.alpha)},
                      {"alpha_error", number(d.alpha_error)},
                      {"beta", number(d.beta)},
                      {"beta_error", number(d.beta_error)},
                      {"samples", d.samples},
                      {"records", d.records},
                      {"over", d.over}};
  if (!d.reason.empty()) j["reason"] = d.reason;
  return j;
}

}  // namespace

nlohmann::json to_json(const AnalysisSummary& s) {
  nlohmann::json averages = nlohmann::json::object();
  for (const auto& [name, e] : s.averages) averages[name] = to_json(e);
  nlohmann::json j = {{"critical_state",
                       {{"reached", s.window.reached},
                        {"strain_begin", number(s.window.strain_begin)},
                        {"strain_end", number(s.window.strain_end)},
                        {"records", s.window.records},
                        {"sheared_strain", number(s.window.sheared_strain)},
                        {"reason", s.window.reason}}},
                      {"averages", averages},
                      {"distributions",
                       {{"normal_force", to_json(s.normal_force)},
                        {"tangential_force", to_json(s.tangential_force)},
                        {"rolling_torque", to_json(s.rolling_torque)}}},
                      {"velocity_profile",
                       {{"y_over_l", numbers(s.velocity_profile.y_over_l)},
                        {"vx_over_v", numbers(s.velocity_profile.vx_over_v)},
                        {"frames", s.velocity_profile.frames},
                        {"over", s.velocity_profile.over},
                        {"slope", number(s.velocity_profile.slope)},
                        {"residual", number(s.velocity_profile.residual)},
                        {"homogeneous", s.velocity_profile.homogeneous}}},
                      {"translation_profile",
                       {{"y_over_l", numbers(s.translation_profile.y_over_l)},
                        {"dx_over_dx_top", numbers(s.translation_profile.vx_over_v)},
                        {"frames", s.translation_profile.frames},
                        {"over", s.translation_profile.over},
                        {"slope", number(s.translation_profile.slope)},
                        {"residual", number(s.translation_profile.residual)},
                        {"homogeneous", s.translation_profile.homogeneous}}},
                      {"transient_hardness", number(s.transient_hardness)},
                      {"peak_q_over_p", number(s.peak_q_over_p)}};
  if (!s.transient_reason.empty()) j["transient_reason"] = s.transient_reason;
  if (!s.velocity_profile.reason.empty())
    j["velocity_profile"]["reason"] = s.velocity_profile.reason;
  nlohmann::json before = nlohmann::json::object();
  for (const auto& [name, value] : s.before_shear) before[name] = number(value);
  j["before_shear"] = before;
  return j;
}

}  // namespace shearcell::analysis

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

nlohmann::json to_json(const StationarityTest& t) {
  return {{"observable", t.observable},
          {"sigma", number(t.sigma)},
          {"inefficiency", number(t.inefficiency)},
          {"reference_records", t.reference_records},
          {"dof", t.dof},
          {"slope", number(t.slope)},
          {"slope_error", number(t.slope_error)},
          {"slope_p", number(t.slope_p)},
          {"half_difference", number(t.half_difference)},
          {"half_difference_error", number(t.half_difference_error)},
          {"half_p", number(t.half_p)},
          {"first_half_slope", number(t.first_half_slope)},
          {"first_half_slope_error", number(t.first_half_slope_error)},
          {"first_half_slope_p", number(t.first_half_slope_p)},
          {"passed", t.passed}};
}

}  // namespace

const char* stage_end_name(StageEnd end) {
  switch (end) {
    case StageEnd::critical_state:
      return "critical_state";
    case StageEnd::strain_cap:
      return "strain_cap";
    case StageEnd::not_yet:
      break;
  }
  return nullptr;
}

nlohmann::json to_json(const AnalysisSummary& s) {
  nlohmann::json averages = nlohmann::json::object();
  for (const auto& [name, e] : s.averages) averages[name] = to_json(e);
  nlohmann::json tests = nlohmann::json::array();
  for (const StationarityTest& t : s.window.tests) tests.push_back(to_json(t));
  nlohmann::json critical = {{"reached", s.window.reached},
                             {"strain_begin", number(s.window.strain_begin)},
                             {"strain_end", number(s.window.strain_end)},
                             {"records", s.window.records},
                             {"sheared_strain", number(s.window.sheared_strain)},
                             {"reason", s.window.reason},
                             {"alpha", number(s.window.alpha)},
                             {"tests", tests}};
  if (s.window.strain_cap) {
    critical["until"] = {{"strain_cap", number(*s.window.strain_cap)},
                         {"ended_by", s.window.ended_by == StageEnd::not_yet
                                          ? nlohmann::json()
                                          : nlohmann::json(stage_end_name(s.window.ended_by))}};
    if (s.window.mu_star_error) {
      critical["until"]["mu_star_error"] = number(*s.window.mu_star_error);
      critical["until"]["mu_star_window_error"] =
          s.window.mu_star_window_error ? number(*s.window.mu_star_window_error) : nlohmann::json();
    }
  }
  nlohmann::json j = {{"critical_state", critical},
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

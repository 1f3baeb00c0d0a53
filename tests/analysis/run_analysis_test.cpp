#include "shearcell/analysis/run_analysis.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <thread>
#include <utility>

#include <gtest/gtest.h>

#include "model_distribution.h"
#include "shearcell/analysis/strain_chunks.h"
#include "synthetic_run.h"

namespace shearcell::analysis {
namespace {

using testing::ModelDistribution;
using testing::synthetic_records;
using testing::SyntheticSeries;

ObservableRecord compress_record() {
  ObservableRecord r;
  r.stage = "compress";
  r.strain = 0;
  r.q_over_p = 0.01;
  return r;
}

/// q/p rises as 3 x strain up to 0.1, then stays at 0.3; e, p, q flat from 0.15.
std::vector<ObservableRecord> hardening_run(std::uint64_t seed) {
  SyntheticSeries s{[](double x) { return x < 0.15 ? 0.25 - 0.05 * x / 0.15 : 0.2; },
                    [](double) { return 1.0; },
                    [](double x) { return x < 0.1 ? 0.01 + 2.9 * x : 0.3; }, 0.002, 0.5};
  return synthetic_records(s, 600, 1.0, seed);
}

TEST(RunAnalysis, EmptyAnalysisIsValidJson) {
  RunAnalysis a;
  EXPECT_EQ(a.sheared_strain(), 0.0);
  const AnalysisSummary s = a.finish();
  EXPECT_FALSE(s.window.reached);
  EXPECT_EQ(s.window.reason, "no shear records yet");
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j.dump().find("nan"), std::string::npos);
  EXPECT_EQ(j.dump().find("inf"), std::string::npos);
  EXPECT_TRUE(j["transient_hardness"].is_null());
  EXPECT_TRUE(j["distributions"]["normal_force"]["alpha"].is_null());
  EXPECT_EQ(j["critical_state"]["reached"], false);
  EXPECT_TRUE(j["averages"].is_object());
  EXPECT_TRUE(j["velocity_profile"]["y_over_l"].is_array());
}

TEST(RunAnalysis, CriticalStateAveragesAndTransientHardness) {
  RunAnalysis a;
  a.add_record(compress_record());
  const auto records = hardening_run(4);
  for (const auto& r : records) a.add_record(r);
  EXPECT_DOUBLE_EQ(a.sheared_strain(), 1.0);
  const AnalysisSummary s = a.finish();
  ASSERT_TRUE(s.window.reached) << s.window.reason;
  EXPECT_NEAR(s.window.strain_begin, 0.15, 0.06);
  ASSERT_EQ(s.averages.size(), averaged_observables().size());
  const Estimate& qp = s.averages.at("q_over_p");
  EXPECT_NEAR(qp.mean, 0.3, qp.error + 1e-4);
  EXPECT_GT(qp.error, 0.0);
  EXPECT_EQ(qp.samples, s.window.records);
  EXPECT_NEAR(s.averages.at("void_ratio").mean, 0.2, s.averages.at("void_ratio").error);
  EXPECT_NEAR(s.transient_hardness, 2.9, 0.15);
  EXPECT_NEAR(s.peak_q_over_p, 0.3, 0.01);
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j["averages"]["q_over_p"]["samples"], qp.samples);
  EXPECT_EQ(j["critical_state"]["reached"], true);
  EXPECT_FALSE(j.contains("transient_reason"));
}

TEST(RunAnalysis, JsonHasTheContractKeys) {
  RunAnalysis a;
  a.add_record(compress_record());
  std::mt19937_64 rng(1);
  for (const auto& r : hardening_run(6)) {
    a.add_record(r);
    std::vector<ContactForce> c(200);
    for (auto& f : c) {
      f.normal_force = std::exponential_distribution<double>(1.0)(rng);
      f.tangential_force = std::exponential_distribution<double>(2.0)(rng);
      f.rolling_torque = std::exponential_distribution<double>(3.0)(rng);
    }
    a.add_contact_forces(r, c);
  }
  const nlohmann::json j = to_json(a.finish());
  for (const char* k : {"reached", "strain_begin", "strain_end", "records", "reason"}) {
    EXPECT_TRUE(j["critical_state"].contains(k)) << k;
  }
  for (const std::string& name : averaged_observables()) {
    ASSERT_TRUE(j["averages"].contains(name)) << name;
    for (const char* k : {"mean", "error", "stddev", "samples"}) {
      EXPECT_TRUE(j["averages"][name][k].is_number()) << name << "." << k;
    }
  }
  for (const char* d : {"normal_force", "tangential_force", "rolling_torque"}) {
    for (const char* k : {"alpha", "alpha_error", "beta", "beta_error", "samples"}) {
      EXPECT_TRUE(j["distributions"][d][k].is_number()) << d << "." << k;
    }
    EXPECT_TRUE(j["distributions"][d]["x"].is_array());
    EXPECT_EQ(j["distributions"][d]["x"].size(), j["distributions"][d]["density"].size());
  }
  EXPECT_TRUE(j["velocity_profile"]["y_over_l"].is_array());
  EXPECT_TRUE(j["velocity_profile"]["vx_over_v"].is_array());
  EXPECT_TRUE(j["transient_hardness"].is_number());
  EXPECT_TRUE(j["peak_q_over_p"].is_number());
}

TEST(RunAnalysis, HardnessOverTheFirstPartOfTheRise) {
  // q/p = 0.3 (1 - exp(-strain / 0.05)): the initial slope is 6, the secant to the peak
  // much less; fitting only the first 20% of the rise gets close to the initial slope.
  AnalysisOptions o;
  o.hardness_rise_fraction = 0.2;
  RunAnalysis a(o);
  ObservableRecord start = compress_record();
  start.q_over_p = 0;
  a.add_record(start);
  SyntheticSeries s{[](double) { return 0.2; }, [](double) { return 1.0; },
                    [](double x) { return 0.3 * (1 - std::exp(-x / 0.05)); }, 0.0005, 0.0};
  for (const auto& r : synthetic_records(s, 1000, 1.0, 8)) a.add_record(r);
  const AnalysisSummary sum = a.finish();
  EXPECT_GT(sum.transient_hardness, 5.0);
  EXPECT_LT(sum.transient_hardness, 6.1);

  RunAnalysis to_peak;
  to_peak.add_record(start);
  for (const auto& r : synthetic_records(s, 1000, 1.0, 8)) to_peak.add_record(r);
  EXPECT_LT(to_peak.finish().transient_hardness, 3.0);
}

TEST(RunAnalysis, ForceDistributionsOverTheCriticalState) {
  RunAnalysis a;
  SyntheticSeries flat{[](double) { return 0.2; }, [](double) { return 1.0; },
                       [](double) { return 0.3; }, 0.002, 0.3};
  const auto records = synthetic_records(flat, 40, 0.5, 2);
  const ModelDistribution model = ModelDistribution::with_unit_mean(-0.16);  // beta 1.243
  std::mt19937_64 rng(77);
  for (const auto& r : records) {
    a.add_record(r);
    std::vector<ContactForce> contacts(5000);
    for (auto& c : contacts) {
      c.normal_force = 3.0 * model.sample(rng);  // the scale is divided out
      c.tangential_force = (rng() % 2 ? 1.0 : -1.0) * 0.4 * model.sample(rng);
      c.rolling_torque = 0;  // no rolling resistance: no distribution, with a reason
    }
    a.add_contact_forces(r, contacts);
  }
  ObservableRecord relax = records.back();
  relax.stage = "relax";
  a.add_contact_forces(relax, std::vector<ContactForce>(10, ContactForce{0, 1, 1e6, 0, 0, 0}));
  const AnalysisSummary s = a.finish();
  ASSERT_TRUE(s.window.reached) << s.window.reason;
  const Distribution& n = s.normal_force;
  EXPECT_EQ(n.over, "critical_state");
  EXPECT_EQ(n.records, s.window.records);
  EXPECT_EQ(n.samples, 5000 * s.window.records);
  EXPECT_NEAR(n.alpha, model.alpha, 3 * n.alpha_error + 0.01);
  EXPECT_NEAR(n.beta, model.beta, 3 * n.beta_error + 0.02);
  EXPECT_LT(n.alpha_error, 0.03);
  EXPECT_NEAR(s.tangential_force.alpha, model.alpha, 3 * s.tangential_force.alpha_error + 0.01);
  EXPECT_NEAR(s.tangential_force.beta, model.beta, 3 * s.tangential_force.beta_error + 0.02);
  EXPECT_EQ(s.rolling_torque.samples, 0);
  EXPECT_EQ(s.rolling_torque.reason,
            "all " + std::to_string(s.window.records) +
                " output steps had only zero values (the law is not in the scene, or nothing "
                "loads it: a rotation threshold that blocks every disc in contact keeps the "
                "rolling springs at rest)");
  const std::string dump = to_json(s).dump();
  EXPECT_EQ(dump.find("nan"), std::string::npos);
}

/// A wall cell of height 10 moving at V = 2: free discs follow vx = V y/L plus noise;
/// the wall discs (which move at V or 0) must not enter the profile.
void add_wall_frame(RunAnalysis& a, const ObservableRecord& r, std::mt19937_64& rng, double slope) {
  DiscState d;
  CellState cell;
  cell.bottom_y = 1.0;
  cell.top_y = 11.0;
  cell.top_vx = 2.0;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 0.05);
  for (int k = 0; k < 400; ++k) {
    const double yl = u(rng);
    const std::size_t i = d.add(0.0, cell.bottom_y + 10.0 * yl, 0.5, 1.0, DiscKind::free);
    d.vx[i] = 2.0 * (slope * yl + g(rng));
  }
  for (int k = 0; k < 20; ++k) {
    // Wall discs sit on the profile's end points; their velocities are made absurd so
    // that counting them would show.
    d.vx[d.add(k, cell.top_y, 0.5, 1.0, DiscKind::top_wall)] = -5.0;
    d.vx[d.add(k, cell.bottom_y, 0.5, 1.0, DiscKind::bottom_wall)] = 5.0;
  }
  const Frame f{0, r.step, r.time, d, cell, nullptr};
  a.add_frame(f, r);
}

TEST(RunAnalysis, VelocityProfileOfALinearShearFlow) {
  RunAnalysis a;
  SyntheticSeries flat{[](double) { return 0.2; }, [](double) { return 1.0; },
                       [](double) { return 0.3; }, 0.002, 0.0};
  const auto records = synthetic_records(flat, 100, 1.0, 3);
  std::mt19937_64 rng(5);
  ObservableRecord compress = compress_record();
  add_wall_frame(a, compress, rng, 5.0);  // not a shear frame: ignored
  for (const auto& r : records) {
    a.add_record(r);
    if (r.step % 5 == 0) add_wall_frame(a, r, rng, 1.0);
  }
  const AnalysisSummary s = a.finish();
  ASSERT_TRUE(s.window.reached) << s.window.reason;
  const VelocityProfile& v = s.velocity_profile;
  EXPECT_EQ(v.over, "critical_state");
  EXPECT_EQ(v.frames, 20);
  ASSERT_EQ(v.y_over_l.size(), 20u);
  for (std::size_t k = 0; k < v.y_over_l.size(); ++k) {
    EXPECT_NEAR(v.y_over_l[k], (static_cast<double>(k) + 0.5) / 20.0, 1e-12);
    EXPECT_NEAR(v.vx_over_v[k], v.y_over_l[k], 0.02) << "bin " << k;
  }
}

TEST(RunAnalysis, AProfileThatSlipsAtTheWallsIsNotHomogeneous) {
  // The discs between the walls move at 0.6 of the affine profile: the wall layers slip.
  for (const double slope : {1.0, 0.6}) {
    RunAnalysis a;
    SyntheticSeries flat{[](double) { return 0.2; }, [](double) { return 1.0; },
                         [](double) { return 0.3; }, 0.002, 0.0};
    std::mt19937_64 rng(5);
    for (const auto& r : synthetic_records(flat, 100, 1.0, 3)) {
      a.add_record(r);
      if (r.step % 5 == 0) add_wall_frame(a, r, rng, slope);
    }
    const VelocityProfile v = a.finish().velocity_profile;
    EXPECT_NEAR(v.slope, slope, 0.02);
    EXPECT_LT(v.residual, 0.02);
    EXPECT_EQ(v.homogeneous, slope == 1.0);
    EXPECT_EQ(v.reason.empty(), slope == 1.0) << v.reason;
    const auto j = to_json(a.finish());
    EXPECT_EQ(j["velocity_profile"]["homogeneous"].get<bool>(), slope == 1.0);
  }
}

TEST(RunAnalysis, TranslationProfileOfABandIsNotHomogeneous) {
  // 300 discs between walls, fixed heights; between frames each moves by the top wall's
  // shift times f(y/L): affine (f = y) or a band in the middle (f a steep ramp around 0.5).
  for (const bool band : {false, true}) {
    RunAnalysis a;
    SyntheticSeries flat{[](double) { return 0.2; }, [](double) { return 1.0; },
                         [](double) { return 0.3; }, 0.002, 0.0};
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.05);
    std::vector<double> x0(300), yl(300);
    for (std::size_t k = 0; k < x0.size(); ++k) {
      x0[k] = 20 * u(rng);
      yl[k] = u(rng);
    }
    const auto f = [&](double y) { return band ? std::clamp((y - 0.4) / 0.2, 0.0, 1.0) : y; };
    int frame = 0;
    for (const auto& r : synthetic_records(flat, 100, 1.0, 3)) {
      a.add_record(r);
      if (r.step % 5 != 0) continue;
      DiscState d;
      CellState cell;
      cell.lx = 20;
      cell.bottom_y = 0;
      cell.top_y = 10;
      cell.top_vx = 1;
      cell.top_x = 3.0 * frame;
      for (std::size_t k = 0; k < x0.size(); ++k) {
        const double x = x0[k] + 3.0 * frame * f(yl[k]) + noise(rng);
        d.add(x - 20 * std::floor(x / 20), 10 * yl[k], 0.5, 1.0, DiscKind::free);
      }
      const Frame fr{frame, r.step, r.time, d, cell, nullptr};
      a.add_frame(fr, r);
      ++frame;
    }
    const AnalysisSummary s = a.finish();
    const VelocityProfile& t = s.translation_profile;
    ASSERT_GT(t.frames, 5);
    if (band) {
      EXPECT_GT(t.slope, 1.2);  // a ramp fitted by a line: steeper than the affine profile
      EXPECT_GT(t.residual, 0.1);
      EXPECT_FALSE(t.homogeneous);
      EXPECT_NE(t.reason.find("shear band"), std::string::npos) << t.reason;
    } else {
      EXPECT_NEAR(t.slope, 1.0, 0.02);
      EXPECT_LT(t.residual, 0.02);
      EXPECT_TRUE(t.homogeneous) << t.reason;
    }
    EXPECT_EQ(s.velocity_profile.homogeneous, t.homogeneous);  // the verdict is repeated
  }
}

TEST(RunAnalysis, BeforeShearKeepsThePreparedPackingsCoordination) {
  RunAnalysis a;
  ObservableRecord early = compress_record(), last = compress_record();
  early.coordination = 1.0;
  last.coordination = 4.06;
  last.coordination_no_rattlers = 4.24;
  last.coordination_free = 3.9;
  last.solid_fraction = 0.81;
  a.add_record(early);
  a.add_record(last);
  SyntheticSeries flat{[](double) { return 0.2; }, [](double) { return 1.0; },
                       [](double) { return 0.3; }, 0.002, 0.0};
  for (auto r : synthetic_records(flat, 50, 1.0, 3)) {
    r.coordination = 3.0;  // the sheared state's value must not leak into before_shear
    a.add_record(r);
  }
  const AnalysisSummary s = a.finish();
  EXPECT_EQ(s.before_shear.at("coordination"), 4.06);
  EXPECT_EQ(s.before_shear.at("coordination_no_rattlers"), 4.24);
  EXPECT_EQ(s.before_shear.at("coordination_free"), 3.9);
  EXPECT_EQ(s.before_shear.at("solid_fraction"), 0.81);
  EXPECT_EQ(to_json(s)["before_shear"]["coordination"].get<double>(), 4.06);
  EXPECT_TRUE(to_json(RunAnalysis().finish())["before_shear"].empty());
}

TEST(RunAnalysis, VelocityProfileLeesEdwardsAndWindowing) {
  RunAnalysis a;
  SyntheticSeries s{[](double) { return 0.2; },
                    [](double x) { return x < 0.5 ? 0.5 + x : 1.0; },  // transient to 0.5
                    [](double) { return 0.3; }, 0.002, 0.0};
  const auto records = synthetic_records(s, 200, 1.0, 3);
  for (const auto& r : records) {
    a.add_record(r);
    DiscState d;
    CellState cell;
    cell.lx = 10;
    cell.ly = 8;
    cell.shear_rate = 0.25;  // V = 2
    for (int k = 0; k < 80; ++k) {
      // Before the critical state the flow is plug-like (a band), after it affine.
      const double y = 0.1 * k;
      const std::size_t i = d.add(0.0, y, 0.5, 1.0, DiscKind::free);
      d.vx[i] = r.strain < 0.5 ? 0.0 : 0.25 * (y - 4.0);
    }
    const Frame f{0, r.step, r.time, d, cell, nullptr};
    a.add_frame(f, r);
  }
  const AnalysisSummary sum = a.finish();
  ASSERT_TRUE(sum.window.reached) << sum.window.reason;
  // A record or two of the transient's end may be in the window (p within its noise).
  ASSERT_GE(sum.window.strain_begin, 0.48);
  const VelocityProfile& v = sum.velocity_profile;
  ASSERT_FALSE(v.y_over_l.empty());
  for (std::size_t k = 0; k < v.y_over_l.size(); ++k) {
    EXPECT_NEAR(v.vx_over_v[k], v.y_over_l[k] - 0.5, 0.03) << "bin " << k;
  }
}

TEST(RunAnalysis, NotReachedSaysWhyAndUsesAllShear) {
  RunAnalysis a;
  SyntheticSeries rising{[](double) { return 0.2; }, [](double x) { return 1.0 + x; },
                         [](double) { return 0.3; }, 0.002, 0.0};
  for (const auto& r : synthetic_records(rising, 100, 0.5, 1)) {
    a.add_record(r);
    a.add_contact_forces(r, std::vector<ContactForce>(10, ContactForce{0, 1, 1.0, 0.5, 0.1, 0}));
  }
  const AnalysisSummary s = a.finish();
  EXPECT_FALSE(s.window.reached);
  EXPECT_NE(s.window.reason.find("p rises"), std::string::npos) << s.window.reason;
  EXPECT_TRUE(s.averages.empty());
  EXPECT_EQ(s.normal_force.over, "all_shear");
  EXPECT_EQ(s.normal_force.samples, 1000);
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j["critical_state"]["reason"], s.window.reason);
}

/// One shear stage to `cap` that ends on the critical state.
Scene shear_until_critical_state(double cap) {
  Scene scene;
  Stage shear;
  shear.kind = StageKind::shear;
  shear.strain = cap;
  shear.until.critical_state = true;
  scene.protocol = {shear};
  return scene;
}

TEST(RunAnalysis, AShearUntilTheCriticalStateSaysWhatEndedIt) {
  const Scene scene = shear_until_critical_state(0.5);
  const AnalysisOptions options = analysis_options_for(scene);
  ASSERT_EQ(options.critical_state_strain_cap, 0.5);
  EXPECT_FALSE(analysis_options_for(Scene{}).critical_state_strain_cap.has_value());

  // p rises all along: the cap is sheared without a critical state.
  SyntheticSeries rising{[](double) { return 0.2; }, [](double x) { return 1.0 + x; },
                         [](double) { return 0.3; }, 0.002, 0.0};
  RunAnalysis capped(options);
  const auto records = synthetic_records(rising, 100, 0.5, 1);
  for (std::size_t k = 0; k + 1 < records.size(); ++k) capped.add_record(records[k]);
  EXPECT_EQ(capped.critical_state().ended_by, StageEnd::not_yet) << "still shearing";
  capped.add_record(records.back());
  const CriticalStateWindow w = capped.critical_state();
  EXPECT_FALSE(w.reached);
  EXPECT_EQ(w.ended_by, StageEnd::strain_cap);
  EXPECT_EQ(w.reason.rfind("the strain cap 0.5 was sheared without a critical state; ", 0), 0u)
      << w.reason;
  const nlohmann::json j = to_json(capped.finish());
  EXPECT_EQ(j["critical_state"]["until"]["ended_by"], "strain_cap");
  EXPECT_EQ(j["critical_state"]["until"]["strain_cap"], 0.5);
  ASSERT_EQ(j["critical_state"]["tests"].size(), 3u);
  EXPECT_EQ(j["critical_state"]["tests"][1]["observable"], "p");
  EXPECT_EQ(j["critical_state"]["tests"][1]["passed"], false);

  // Flat: the detector ends it.
  RunAnalysis flat(options);
  SyntheticSeries steady{[](double) { return 0.2; }, [](double) { return 1.0; },
                         [](double) { return 0.3; }, 0.002, 0.0};
  for (const auto& r : synthetic_records(steady, 100, 0.4, 2)) flat.add_record(r);
  EXPECT_TRUE(flat.critical_state().reached);
  EXPECT_EQ(flat.critical_state().ended_by, StageEnd::critical_state);
  EXPECT_EQ(to_json(flat.finish())["critical_state"]["until"]["ended_by"], "critical_state");
}

TEST(RunAnalysis, AnErrorBarTargetEndsTheShearOnlyOnceMuStarIsThatPrecise) {
  Scene scene = shear_until_critical_state(0.8);
  const AnalysisOptions plain_options = analysis_options_for(scene);
  scene.protocol[0].until.mu_star_error = 2.5e-4;
  const AnalysisOptions options = analysis_options_for(scene);
  ASSERT_EQ(options.critical_state_mu_star_error, 2.5e-4);
  EXPECT_FALSE(plain_options.critical_state_mu_star_error.has_value());

  // Stationary from the start, white noise of 0.002 on q and p: mu* = q/p scatters by
  // about 0.002 sqrt(1 + 0.3^2) / 1, so its error bar over n records is 3 x that / sqrt(n).
  SyntheticSeries steady{[](double) { return 0.2; }, [](double) { return 1.0; },
                         [](double) { return 0.3; }, 0.002, 0.0};
  const auto records = synthetic_records(steady, 800, 0.8, 5);
  RunAnalysis plain(plain_options), precise(options);
  std::size_t plain_end = 0, precise_end = 0;
  double error_at_end = 0, error_before_end = 0;
  for (std::size_t k = 0; k < records.size(); ++k) {
    plain.add_record(records[k]);
    precise.add_record(records[k]);
    if (!plain_end && plain.critical_state().ended_by == StageEnd::critical_state)
      plain_end = k + 1;
    const CriticalStateWindow w = precise.critical_state();
    if (w.ended_by == StageEnd::critical_state) {
      precise_end = k + 1;
      error_at_end = w.mu_star_window_error.value();
      break;
    }
    if (w.reached) {
      EXPECT_EQ(w.ended_by, StageEnd::not_yet) << "reached but not precise: still shearing";
      EXPECT_NE(w.reason.find("above the target 0.00025"), std::string::npos) << w.reason;
      error_before_end = w.mu_star_window_error.value();
    }
  }
  ASSERT_GT(plain_end, 0u);
  ASSERT_GT(precise_end, plain_end) << "the target asks for more records than the detector";
  EXPECT_LE(error_at_end, 2.5e-4);
  EXPECT_GT(error_before_end, 2.5e-4);
  // The analytic error bar of the window's mean at the record the stage ended.
  const CriticalStateWindow w = precise.critical_state();
  const double analytic = 3 * 0.002 * std::sqrt(1 + 0.09) / std::sqrt(double(w.records));
  EXPECT_NEAR(error_at_end, analytic, 0.3 * analytic);
  const nlohmann::json j = to_json(precise.finish());
  EXPECT_EQ(j["critical_state"]["until"]["mu_star_error"], 2.5e-4);
  EXPECT_EQ(j["critical_state"]["until"]["mu_star_window_error"], error_at_end);
  EXPECT_EQ(j["averages"]["mu_star"]["error"], error_at_end);

  // A target no run of this length meets: the cap ends the shear and says why.
  scene.protocol[0].until.mu_star_error = 1e-9;
  RunAnalysis unmet(analysis_options_for(scene));
  for (const auto& r : records) unmet.add_record(r);
  const CriticalStateWindow capped = unmet.critical_state();
  EXPECT_TRUE(capped.reached);
  EXPECT_EQ(capped.ended_by, StageEnd::strain_cap);
  EXPECT_EQ(capped.reason.rfind(
                "the strain cap 0.8 was sheared before mu*'s error bar met until.mu_star_error", 0),
            0u)
      << capped.reason;
}

TEST(RunAnalysis, MemoryIsBoundedByTheChunkCount) {
  AnalysisOptions o;
  o.max_chunks = 8;
  RunAnalysis a(o);
  SyntheticSeries flat{[](double) { return 0.2; }, [](double) { return 1.0; },
                       [](double) { return 0.3; }, 0.002, 0.0};
  const auto records = synthetic_records(flat, 1000, 1.0, 1);
  for (const auto& r : records) {
    a.add_record(r);
    a.add_contact_forces(r, std::vector<ContactForce>(3, ContactForce{0, 1, 1.0, 0.5, 0.1, 0}));
  }
  const AnalysisSummary s = a.finish();
  ASSERT_TRUE(s.window.reached);
  // Chunks of 128+ records: the window's start is resolved to a chunk, so fewer (never
  // more) records than the window's are merged, and at least the chunks fully inside.
  EXPECT_LE(s.normal_force.records, s.window.records);
  EXPECT_GE(s.normal_force.records, s.window.records - 2 * 1000 / 8);
}

TEST(StrainChunks, CoarsensPairwiseAndKeepsEverything) {
  struct Sum {
    int v = 0;
    void merge(const Sum& o) { v += o.v; }
  };
  StrainChunks<Sum> c(4);
  for (int k = 0; k < 10; ++k) c.add(0.1 * k, Sum{1});
  EXPECT_LE(c.size(), 4u);
  EXPECT_EQ(c.merged_from(-1.0, Sum{}).v, 10);
  EXPECT_EQ(c.items_per_chunk(), 4);
  // Chunks start at strains 0, 0.4, 0.8: from 0.35 on, the two last are merged.
  EXPECT_EQ(c.merged_from(0.35, Sum{}).v, 6);
}

/// A flat shear run (critical state from the start) with the paper's force distributions:
/// records and their contacts, the rolling torques zero at every fifth output step.
struct ForcedRun {
  std::vector<ObservableRecord> records;
  std::vector<std::vector<ContactForce>> contacts;
};

ForcedRun forced_run(int count, std::uint64_t seed) {
  SyntheticSeries flat{[](double) { return 0.2; }, [](double) { return 1.0; },
                       [](double) { return 0.3; }, 0.002, 0.3};
  ForcedRun run;
  run.records = synthetic_records(flat, count, 1.0, seed);
  const ModelDistribution model = ModelDistribution::with_unit_mean(-0.16);
  std::mt19937_64 rng(seed + 100);
  for (std::size_t k = 0; k < run.records.size(); ++k) {
    std::vector<ContactForce> c(300);
    for (auto& f : c) {
      f.normal_force = 2.0 * model.sample(rng);
      f.tangential_force = (rng() % 2 ? 1.0 : -1.0) * 0.3 * model.sample(rng);
      f.rolling_torque = k % 5 == 0 ? 0.0 : 0.1 * model.sample(rng);
    }
    run.contacts.push_back(std::move(c));
  }
  return run;
}

/// Feeds records [begin, end) and, when `forces`, their contacts.
void feed(RunAnalysis& a, const ForcedRun& run, std::size_t begin, std::size_t end, bool forces) {
  for (std::size_t k = begin; k < end; ++k) {
    a.add_record(run.records[k]);
    if (forces) a.add_contact_forces(run.records[k], run.contacts[k]);
  }
}

TEST(RunAnalysis, ContactForceStateRoundTripIsExact) {
  AnalysisOptions o;
  o.max_chunks = 8;  // 300 output steps: coarsened five times
  const ForcedRun run = forced_run(300, 11);
  RunAnalysis a(o);
  a.add_record(compress_record());
  feed(a, run, 0, run.records.size(), true);
  const ContactForceState st = a.contact_force_state();
  EXPECT_EQ(st.items_per_chunk, 64);
  EXPECT_LE(st.chunk_count(), 8u);
  EXPECT_EQ(st.counts.size(), st.chunk_count() * ContactForceState::kKinds * ForceHistogram::kBins);

  RunAnalysis b(o);  // records only, then the saved forces
  b.add_record(compress_record());
  feed(b, run, 0, run.records.size(), false);
  EXPECT_NE(to_json(b.finish()), to_json(a.finish())) << "the forces must matter";
  b.restore_contact_force_state(st);
  EXPECT_EQ(b.contact_force_state(), st);
  const AnalysisSummary sa = a.finish(), sb = b.finish();
  ASSERT_TRUE(sa.window.reached) << sa.window.reason;
  EXPECT_GT(sa.normal_force.samples, 0);
  EXPECT_TRUE(std::isfinite(sa.normal_force.alpha) && std::isfinite(sa.rolling_torque.beta));
  EXPECT_EQ(to_json(sb), to_json(sa));  // every count, density and fit, exactly
}

TEST(RunAnalysis, RestoredForcesContinueAsTheUninterruptedRun) {
  // A run checkpointed after 137 of 300 output steps, then resumed in a new analysis: the
  // records are fed again (from the trajectory), the forces restored, and the rest fed.
  AnalysisOptions o;
  o.max_chunks = 8;
  const ForcedRun run = forced_run(300, 12);
  const std::size_t cut = 137;
  RunAnalysis whole(o), before(o), resumed(o), unrestored(o);
  feed(whole, run, 0, run.records.size(), true);
  feed(before, run, 0, cut, true);
  const ContactForceState saved = before.contact_force_state();
  EXPECT_GT(saved.items_per_chunk, 1);  // coarsened before the cut too
  feed(resumed, run, 0, cut, false);
  resumed.restore_contact_force_state(saved);
  feed(resumed, run, cut, run.records.size(), true);
  EXPECT_EQ(resumed.contact_force_state(), whole.contact_force_state());
  EXPECT_EQ(to_json(resumed.finish()), to_json(whole.finish()));
  // Without the restore the distributions are those of the part after the cut only.
  feed(unrestored, run, 0, cut, false);
  feed(unrestored, run, cut, run.records.size(), true);
  EXPECT_NE(to_json(unrestored.finish())["distributions"],
            to_json(whole.finish())["distributions"]);
}

TEST(RunAnalysis, RestoreRejectsAnInconsistentStateAndKeepsItsOwn) {
  const ForcedRun run = forced_run(40, 13);
  RunAnalysis a;
  feed(a, run, 0, run.records.size(), true);
  const ContactForceState good = a.contact_force_state();
  const nlohmann::json before = to_json(a.finish());
  ContactForceState bad = good;
  bad.counts.pop_back();
  EXPECT_THROW(a.restore_contact_force_state(bad), std::invalid_argument);
  bad = good;
  bad.items[1] = 5;  // more than items_per_chunk (1: not coarsened)
  EXPECT_THROW(a.restore_contact_force_state(bad), std::invalid_argument);
  bad = good;
  bad.totals[0] = 0;  // fewer samples than binned
  EXPECT_THROW(a.restore_contact_force_state(bad), std::invalid_argument);
  bad = good;
  std::swap(bad.strain_begin[0], bad.strain_begin[3]);
  EXPECT_THROW(a.restore_contact_force_state(bad), std::invalid_argument);
  EXPECT_EQ(a.contact_force_state(), good);
  EXPECT_EQ(to_json(a.finish()), before);
  // An empty state (a checkpoint before any shear output) empties the accumulator.
  a.restore_contact_force_state(ContactForceState{});
  EXPECT_EQ(a.finish().normal_force.samples, 0);
}

TEST(StrainChunks, RestoreIntoASmallerCapacityCoarsens) {
  struct Sum {
    int v = 0;
    void merge(const Sum& o) { v += o.v; }
  };
  StrainChunks<Sum> big(16);
  for (int k = 0; k < 12; ++k) big.add(0.1 * k, Sum{1});
  StrainChunks<Sum> small(4);
  small.restore(big.items_per_chunk(), big.chunks());
  EXPECT_EQ(small.size(), 3u);
  EXPECT_EQ(small.items_per_chunk(), 4);
  EXPECT_EQ(small.merged_from(-1.0, Sum{}).v, 12);
  StrainChunks<Sum> same(16);
  same.restore(big.items_per_chunk(), big.chunks());
  for (int k = 12; k < 40; ++k) {
    big.add(0.1 * k, Sum{1});
    same.add(0.1 * k, Sum{1});
  }
  ASSERT_EQ(same.size(), big.size());
  EXPECT_EQ(same.items_per_chunk(), big.items_per_chunk());
  for (std::size_t k = 0; k < big.size(); ++k) {
    EXPECT_EQ(same.chunks()[k].strain_begin, big.chunks()[k].strain_begin);
    EXPECT_EQ(same.chunks()[k].items, big.chunks()[k].items);
    EXPECT_EQ(same.chunks()[k].data.v, big.chunks()[k].data.v);
  }
}

TEST(RunAnalysis, FinishWhileFeedingFromAnotherThread) {
  RunAnalysis a;
  SyntheticSeries flat{[](double) { return 0.2; }, [](double) { return 1.0; },
                       [](double) { return 0.3; }, 0.002, 0.3};
  const auto records = synthetic_records(flat, 2000, 1.0, 1);
  std::thread feeder([&] {
    for (const auto& r : records) {
      a.add_record(r);
      a.add_contact_forces(r, std::vector<ContactForce>(4, ContactForce{0, 1, 1.0, 0.5, 0.1, 0}));
    }
  });
  for (int k = 0; k < 20; ++k) (void)to_json(a.finish()).dump();
  feeder.join();
  EXPECT_TRUE(a.finish().window.reached);
}

}  // namespace
}  // namespace shearcell::analysis

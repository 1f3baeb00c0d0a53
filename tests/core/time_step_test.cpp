// The time step follows the stiffest mode (physics.md "Integration", turn 2): the half
// periods of the tangential and rolling springs measured on a two-disc pair against the
// formulas, and the governing mode of the stiff-spring scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

using testing::disc_mass;

constexpr double kRadius = 0.5;
constexpr double kNormalStiffness = 100;  // linear: a slow normal mode, t_c ~ 0.2
constexpr double kOverlap = 0.01;         // start pressed together, at rest

/// Two equal discs pressed together along x; they separate after half a normal period,
/// during which the stiff spring under test oscillates many times (mu_s = 10: no slip).
Scene pressed_pair(ContactModel contact, double tangential_speed, double spin) {
  const double x0 = 5.0, gap = 2 * kRadius - kOverlap;
  std::vector<ListedDisc> discs = {{{x0 + gap, 5}, kRadius, {0, 0.5 * tangential_speed}, spin},
                                   {{x0, 5}, kRadius, {0, -0.5 * tangential_speed}, -spin}};
  Scene s = testing::listed_scene(discs, {12, 12}, contact, 0, 1, true);
  s.integration.dt.reset();
  s.integration.dt_fraction = 0.005;
  s.integration.characteristic_overlap = kOverlap;  // linear needs none; harmless
  s.protocol[0].steps.reset();
  s.protocol[0].time = 0.08;  // less than half the normal period: the contact holds
  return s;
}

struct Oscillation {
  double half_period = 0;
  double amplitude_growth = 0;  ///< last over first full swing between zeros
};

/// Mean spacing of the sign changes of the torque on disc 0 (the spring's extension times
/// its lever) = one half period; the peaks between them show whether the undamped spring
/// keeps its energy.
Oscillation measure_oscillation(const Scene& scene, RunInfo* info_out) {
  Simulation sim(scene);
  EXPECT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  std::vector<double> crossings, peaks;
  double last_w = 0, last_t = 0, peak = 0;
  bool started = false;
  testing::FrameProbe probe([&](const Frame& f) {
    const double w = f.discs.torque[0];  // proportional to the spring's extension
    if (started && w * last_w < 0) {     // linear interpolation of the zero
      crossings.push_back(last_t + (f.time - last_t) * last_w / (last_w - w));
      if (crossings.size() > 1) peaks.push_back(peak);
      peak = 0;
    }
    peak = std::max(peak, std::abs(w));
    if (w != 0) {
      last_w = w;
      last_t = f.time;
      started = true;
    }
  });
  const RunResult r = testing::run_to_end(sim, probe);
  EXPECT_EQ(r.status, RunStatus::succeeded);
  if (info_out) *info_out = sim.info();
  EXPECT_GE(crossings.size(), 4u) << "the spring must oscillate for the test to mean anything";
  if (crossings.size() < 3) return {};
  return {(crossings.back() - crossings.front()) / double(crossings.size() - 1),
          peaks.back() / peaks.front()};
}

ContactModel linear_normal() {
  ContactModel m;
  m.normal = {NormalModel::linear, kNormalStiffness, 0};
  return m;
}

TEST(TimeStep, TangentialHalfPeriodOfAPairMatchesTheFormula) {
  ContactModel m = linear_normal();
  const double k_t = 5e4;
  m.tangential = testing::spring(k_t, 0, 10, 10);
  // Tangential motion: opposite vertical velocities, which the spring turns into spin.
  RunInfo info;
  const Oscillation o = measure_oscillation(pressed_pair(m, 0.02, 0), &info);
  const double measured = o.half_period;
  // Undamped and static: the swing keeps its size (a spring force lagging one step
  // behind the positions grew it by ~2.5% per half period at this step).
  EXPECT_NEAR(o.amplitude_growth, 1, 0.01);
  const double m_ij = 0.5 * disc_mass(kRadius), r_ij = 0.5 * kRadius;
  // 1/m_t = sum (1/m + a^2/J) with a = R - h/2: the test's exact inertia of the mode.
  const double a = kRadius - 0.5 * kOverlap, j = 0.5 * disc_mass(kRadius) * kRadius * kRadius;
  const double m_t = 1.0 / (2 * (1 / disc_mass(kRadius) + a * a / j));
  EXPECT_NEAR(measured, std::numbers::pi * std::sqrt(m_t / (k_t * r_ij)), 0.01 * measured);
  // The engine's estimate takes a = R (m_t = m_ij / 3) and governs the step with it.
  EXPECT_EQ(info.time_step_mode, "tangential");
  EXPECT_NEAR(info.t_tangential, std::numbers::pi * std::sqrt(m_ij / 3 / (k_t * r_ij)),
              1e-12 * info.t_tangential);
  EXPECT_NEAR(info.t_tangential, measured, 0.02 * measured);
  EXPECT_NEAR(info.dt, 0.005 * info.t_tangential, 1e-15);
}

TEST(TimeStep, RollingHalfPeriodOfAPairMatchesTheFormula) {
  ContactModel m = linear_normal();
  const double k_r = 2e5;
  m.rolling = testing::spring(k_r, 0, 10, 10);
  RunInfo info;
  const Oscillation o = measure_oscillation(pressed_pair(m, 0, 0.01), &info);
  const double measured = o.half_period;
  EXPECT_NEAR(o.amplitude_growth, 1, 0.01);
  const double r_ij = 0.5 * kRadius, j = 0.5 * disc_mass(kRadius) * kRadius * kRadius;
  const double j_ij = 0.5 * j;
  const double expected = std::numbers::pi * std::sqrt(j_ij / (k_r * r_ij * r_ij * r_ij));
  EXPECT_NEAR(measured, expected, 0.01 * expected);
  EXPECT_EQ(info.time_step_mode, "rolling");
  EXPECT_NEAR(info.t_rolling, expected, 1e-12 * expected);
}

TEST(TimeStep, NormalModeGovernsSoftSprings) {
  ContactModel m = linear_normal();
  m.tangential = testing::spring(10, 0, 10, 10);
  m.rolling = testing::spring(10, 0, 10, 10);
  Simulation sim(pressed_pair(m, 0.02, 0));
  ASSERT_FALSE(sim.setup_failure());
  EXPECT_EQ(sim.info().time_step_mode, "normal");
  EXPECT_DOUBLE_EQ(sim.info().dt, 0.005 * sim.info().t_c);
  EXPECT_GT(sim.info().t_tangential, sim.info().t_c);
}

/// The stiff-spring scene: 400 discs between walls, Hertz 1e4 at sigma 1,
/// k_t = 4e4, k_r = 1e4 (paper radii 4:1).
Scene stiff_spring_walls() {
  Scene s;
  s.name = "stiff springs";
  s.particles.count = 400;
  s.particles.radius = {RadiusDistribution::uniform_mass, 0.25, 1.0};
  s.boundary.type = BoundaryType::walls;
  s.boundary.confining_pressure = 1.0;
  s.contact.normal = {NormalModel::hertz, 1e4, 0};
  s.contact.tangential = testing::spring(4e4, 0, 0.4, 0.32);
  s.contact.rolling = testing::spring(1e4, 0, 0.1, 0.08);
  Stage compress;
  compress.kind = StageKind::compress;
  s.protocol = {compress};
  s.integration.dt_fraction = 0.02;
  return s;
}

TEST(TimeStep, StiffSpringSceneIsGovernedByTheTangentialSpring) {
  Simulation sim(stiff_spring_walls());
  ASSERT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  const RunInfo& info = sim.info();
  EXPECT_EQ(info.time_step_mode, "tangential");
  EXPECT_LT(info.t_tangential, info.t_c);
  EXPECT_LT(info.t_tangential, info.t_rolling);
  EXPECT_DOUBLE_EQ(info.dt, 0.02 * info.t_tangential);
  EXPECT_DOUBLE_EQ(info.time_step_period, info.t_tangential);
}

}  // namespace
}  // namespace shearcell

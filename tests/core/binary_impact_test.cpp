// Two-disc impacts against the analytic results of physics.md: Hertz contact duration and
// maximum overlap, restitution, oblique impact in gross sliding, rolling resistance.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

using testing::FrameProbe;
using testing::listed_scene;

struct ImpactTrace {
  std::vector<double> t, overlap;
  double vx_i = 0, vy_i = 0, omega_i = 0, vx_j = 0, omega_j = 0;
};

constexpr double kR = 0.5;

/// Head-on (optionally oblique, optionally spinning) impact of two equal discs along x.
ImpactTrace impact(const ContactModel& model, double v_normal, double v_tangential, double omega_i,
                   double omega_j, double dt, std::int64_t steps) {
  const double gap = 0.01;
  std::vector<ListedDisc> discs = {
      {{10 + kR + gap / 2, 10}, kR, {-v_normal / 2, v_tangential / 2}, omega_i},
      {{10 - kR - gap / 2, 10}, kR, {v_normal / 2, -v_tangential / 2}, omega_j}};
  Scene scene = listed_scene(discs, {20, 20}, model, dt, steps);
  Simulation sim(scene);
  EXPECT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  ImpactTrace trace;
  FrameProbe probe([&](const Frame& f) {
    const double dx = f.discs.x[0] - f.discs.x[1], dy = f.discs.y[0] - f.discs.y[1];
    trace.t.push_back(f.time);
    trace.overlap.push_back(2 * kR - std::hypot(dx, dy));
  });
  CancelToken cancel;
  const RunResult result = sim.run(probe, cancel);
  EXPECT_EQ(result.status, RunStatus::succeeded);
  const auto& d = sim.discs();
  trace.vx_i = d.vx[0];
  trace.vy_i = d.vy[0];
  trace.omega_i = d.omega[0];
  trace.vx_j = d.vx[1];
  trace.omega_j = d.omega[1];
  return trace;
}

/// Times where the overlap crosses zero, linearly interpolated between frames.
std::pair<double, double> contact_interval(const ImpactTrace& tr) {
  double start = -1, end = -1;
  for (std::size_t k = 1; k < tr.t.size(); ++k) {
    const double a = tr.overlap[k - 1], b = tr.overlap[k];
    const double cross = tr.t[k - 1] + (tr.t[k] - tr.t[k - 1]) * a / (a - b);
    if (a <= 0 && b > 0 && start < 0) start = cross;
    if (a > 0 && b <= 0 && start >= 0 && end < 0) end = cross;
  }
  return {start, end};
}

struct HertzPair {
  double m_ij, k_eff, h_max, t_contact;
};

HertzPair hertz_pair(double k_n, double v0) {
  const double m = std::numbers::pi * kR * kR;
  HertzPair p;
  p.m_ij = m / 2;
  p.k_eff = k_n * std::sqrt(kR / 2);
  p.h_max = std::pow(5 * p.m_ij * v0 * v0 / (4 * p.k_eff), 0.4);
  p.t_contact = 3.21807 * std::pow(p.m_ij / p.k_eff, 0.4) * std::pow(v0, -0.2);
  return p;
}

TEST(HertzImpact, DurationAndMaximumOverlapMatchTheory) {
  const double k_n = 1e4, v0 = 1.0;
  const HertzPair pair = hertz_pair(k_n, v0);
  EXPECT_NEAR(pair.t_contact, 2.94327 * pair.h_max / v0, 1e-4 * pair.t_contact);
  const double dt = pair.t_contact / 50;
  const auto steps = static_cast<std::int64_t>((0.01 / v0 + pair.t_contact) / dt) + 20;
  const ImpactTrace tr = impact(testing::hertz(k_n), v0, 0, 0, 0, dt, steps);
  const auto [start, end] = contact_interval(tr);
  ASSERT_GT(start, 0);
  ASSERT_GT(end, start);
  EXPECT_NEAR(end - start, pair.t_contact, 0.01 * pair.t_contact);
  const double h_max = *std::max_element(tr.overlap.begin(), tr.overlap.end());
  EXPECT_NEAR(h_max, pair.h_max, 0.01 * pair.h_max);
}

TEST(HertzImpact, UndampedRestitutionIsOne) {
  const HertzPair pair = hertz_pair(1e4, 1.0);
  const double dt = pair.t_contact / 50;
  const ImpactTrace tr = impact(testing::hertz(1e4), 1.0, 0, 0, 0, dt, 200);
  const double restitution = (tr.vx_i - tr.vx_j) / 1.0;
  EXPECT_NEAR(restitution, 1.0, 1e-3);
}

TEST(HertzImpact, DampingLowersRestitutionMonotonically) {
  const HertzPair pair = hertz_pair(1e4, 1.0);
  const double dt = pair.t_contact / 50;
  double previous = 1.0 + 1e-3;
  for (double gamma : {0.0, 5.0, 20.0, 50.0, 100.0}) {
    const ImpactTrace tr = impact(testing::hertz(1e4, gamma), 1.0, 0, 0, 0, dt, 400);
    const double restitution = tr.vx_i - tr.vx_j;
    EXPECT_LT(restitution, previous) << "gamma_n = " << gamma;
    EXPECT_GT(restitution, 0.0) << "gamma_n = " << gamma;
    previous = restitution;
  }
  EXPECT_LT(previous, 0.9);
}

TEST(LinearImpact, DurationIsHalfThePeriod) {
  ContactModel model;
  model.normal = {NormalModel::linear, 1e4, 0};
  const double m_ij = std::numbers::pi * kR * kR / 2;
  const double t_contact = std::numbers::pi * std::sqrt(m_ij / 1e4);
  const ImpactTrace tr = impact(model, 1.0, 0, 0, 0, t_contact / 50, 150);
  const auto [start, end] = contact_interval(tr);
  EXPECT_NEAR(end - start, t_contact, 0.01 * t_contact);
}

TEST(ObliqueImpact, GrossSlidingTransfersMuTimesTheNormalImpulse) {
  // Stiff contact, so that the normal hardly turns while the discs slide past each other;
  // the discs start touching, offset so that the line of centres is along x mid-contact.
  const double mu = 0.2, k_n = 1e8, v_n = 1.0, v_t = 2.5;
  ContactModel model = testing::hertz(k_n);
  model.tangential = testing::spring(1e7, 0, mu, mu);
  const HertzPair pair = hertz_pair(k_n, v_n);
  const double dt = pair.t_contact / 100;
  const double offset = 0.5 * v_t * pair.t_contact;
  std::vector<ListedDisc> discs = {{{10 + kR, 10 - offset / 2}, kR, {-v_n / 2, v_t / 2}, 0},
                                   {{10 - kR, 10 + offset / 2}, kR, {v_n / 2, -v_t / 2}, 0}};
  Scene scene = listed_scene(discs, {20, 20}, model, dt, 300, false);
  Simulation sim(scene);
  RunObserver none;
  CancelToken cancel;
  ASSERT_EQ(sim.run(none, cancel).status, RunStatus::succeeded);
  const auto& d = sim.discs();
  const double m = std::numbers::pi * kR * kR, inertia = 0.5 * m * kR * kR;
  const double normal_impulse = m * (d.vx[0] - (-v_n / 2));   // on i, along +x
  const double tangential_impulse = m * (d.vy[0] - v_t / 2);  // on i, along +y
  EXPECT_NEAR(normal_impulse, 2 * pair.m_ij * v_n, 0.01 * normal_impulse);
  // Still sliding at the end (v_t > 6 mu v_n for equal discs), so the whole impulse is
  // kinetic: friction on i points -y with mu times the normal impulse.
  EXPECT_NEAR(tangential_impulse, -mu * normal_impulse, 0.01 * mu * normal_impulse);
  // Lever ~R about each centre: both discs gain R mu P_n / J of spin, the same way.
  EXPECT_NEAR(inertia * d.omega[0], kR * mu * normal_impulse, 0.01 * kR * mu * normal_impulse);
  EXPECT_NEAR(d.omega[0], d.omega[1], 1e-9 * std::abs(d.omega[0]));
}

TEST(RollingResistance, BrakesTheRelativeSpinByMuRTimesTheNormalImpulse) {
  const double mu_r = 0.1, k_n = 1e6, v_n = 1.0, w0 = 10.0;
  ContactModel model = testing::hertz(k_n);
  model.rolling = testing::spring(1e8, 0, mu_r, mu_r);
  const HertzPair pair = hertz_pair(k_n, v_n);
  const double dt = pair.t_contact / 100;
  const ImpactTrace tr = impact(model, v_n, 0, w0, -w0, dt, 400);
  const double m = std::numbers::pi * kR * kR, inertia = 0.5 * m * kR * kR;
  const double normal_impulse = 2 * pair.m_ij * v_n;
  const double r_ij = kR / 2;
  // Braking, never reversing: the relative spin drops by 2 R_ij mu_r P_n / J.
  EXPECT_LT(tr.omega_i, w0);
  EXPECT_GT(tr.omega_i, 0);
  EXPECT_NEAR(inertia * (tr.omega_i - w0), -r_ij * mu_r * normal_impulse,
              0.01 * r_ij * mu_r * normal_impulse);
  // tau_j = -tau_i: equal and opposite spin changes.
  EXPECT_NEAR(tr.omega_i - w0, -(tr.omega_j + w0), 1e-9);
}

}  // namespace
}  // namespace shearcell
